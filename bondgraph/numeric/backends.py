"""Backends by name: the one place that knows every kind of numeric model.

:mod:`bondgraph.numeric.model` (numpy) and :mod:`bondgraph.numeric.compiled`
(C) do not import each other's factory; this table imports the compiled
backend only when it is asked for (it needs a C compiler, numpy does not).
"""

from __future__ import annotations

from ..exceptions import ParameterError
from .model import NumericModel

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..equations import StateEquations

__all__ = ["BACKENDS", "numeric_model"]


def _compiled_backend(eqs, **options):
    from .compiled import compiled_model
    return compiled_model(eqs, **options)


#: Backends by name: a factory taking (eqs) and returning a NumericModel-like object.
BACKENDS = {"numpy": lambda eqs, **kw: NumericModel(eqs, backend="numpy"),
            "compiled": _compiled_backend}


def numeric_model(eqs: StateEquations, backend: str = "numpy", **options) -> NumericModel:
    """Make the numeric model of ``eqs`` with the named backend.

    Parameters
    ----------
    eqs : StateEquations
    backend : str
        A key of :data:`BACKENDS` (``"numpy"``, ``"compiled"``).
    **options
        Passed to the backend (e.g. ``use_cache``, ``jacobian`` for ``"compiled"``).
    """
    if backend not in BACKENDS:
        raise ParameterError(f"unknown backend {backend!r}; expected one of "
                             f"{sorted(BACKENDS)}")
    return BACKENDS[backend](eqs, **options)
