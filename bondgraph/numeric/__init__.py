"""Numeric layer: generated code for StateEquations, and the backends that run it."""

from .codegen import python_source
from .backends import BACKENDS, numeric_model
from .model import NumericModel

__all__ = ["python_source", "NumericModel", "numeric_model", "BACKENDS"]
