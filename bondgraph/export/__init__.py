"""Exporters: LaTeX and Python source of state equations."""

from .latex import to_latex
from .python import to_python

__all__ = ["to_latex", "to_python"]
