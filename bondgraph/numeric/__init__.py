"""Numeric layer: generated code for StateEquations, and the backends that run it."""

from .._lazy import lazy_exports
from .backends import BACKENDS, numeric_model
from .model import NumericModel

__all__ = ["python_source", "NumericModel", "numeric_model", "BACKENDS"]

# The code generator imports SymPy (0.2 s), which running a model loaded from
# the cache does not need.
__getattr__, __dir__ = lazy_exports(globals(), {"python_source": "codegen"})
