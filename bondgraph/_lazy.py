"""Names of a package imported on first use (PEP 562).

A package whose public names live in modules that import SymPy (the element
library, the equation layer, the drill-string component) resolves them when
they are first asked for, so that a process that runs a model loaded from the
cache never imports those modules.
"""

import importlib

__all__ = ["lazy_exports"]


def lazy_exports(namespace: dict, table: dict) -> tuple:
    """``(__getattr__, __dir__)`` for a package's namespace.

    Parameters
    ----------
    namespace : dict
        The package's ``globals()``; a name, once imported, is kept there.
    table : dict
        Public name -> the submodule (relative, ``"graph"``) that defines it.

    Returns
    -------
    (callable, callable)
        To be assigned to ``__getattr__`` and ``__dir__`` of the package.
    """
    package = namespace["__name__"]

    def __getattr__(name):
        if name in table:
            value = getattr(importlib.import_module(f".{table[name]}", package), name)
            namespace[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(namespace) | set(table) | set(namespace.get("__all__", ())))

    return __getattr__, __dir__
