"""Numeric layer: generated code for StateEquations, and the backends that run it."""

from .codegen import python_source
from .model import BACKENDS, NumericModel, numeric_model

__all__ = ["python_source", "NumericModel", "numeric_model", "BACKENDS"]
