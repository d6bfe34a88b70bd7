"""The registry of case studies, and what a case module provides.

A case study is a module registered under a name in the entry-point group
``bondgraph.cases`` of an installed distribution (this project registers
``case1`` ... ``drilling`` in its ``pyproject.toml``); the library finds them
there, so no library module imports the application packages. A case module
satisfies :class:`CaseModule`; what it may offer beyond that is read through
:func:`feature` (one place, not ``getattr`` scattered through the callers).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from .exceptions import ModelFileError

if TYPE_CHECKING:
    from types import ModuleType

    from .graph import BondGraph

__all__ = ["CaseModule", "GROUP", "OPTIONAL", "registered", "case_module", "feature",
           "case_commands"]

#: The entry-point group case studies are registered in.
GROUP = "bondgraph.cases"

#: What a case module may offer besides :class:`CaseModule`, and what for.
OPTIONAL = {
    "main": "main(argv=None) -> int: `python -m` of the module",
    "source_hash": "source_hash() -> str: a digest of the sources its models are made by; "
                   "the command line then keeps the built graph and equations in the "
                   "model cache under it",
    "format_summary": "format_summary(summary) -> str: the summary `bondgraph run` prints",
    "DEFAULTS": "dict of the build options and their defaults (the options --set names)",
    "TUNABLE": "dict option -> (parameter, conversion): options that are parameters of "
               "the built model (swept without a rebuild)",
    "load": "load(backend=..., **options) -> (case, equations, numeric): a cached build "
            "a parameter study uses as it is",
    "RUN_ARGUMENTS": "dict flag -> argparse keywords: arguments `bondgraph run CASE` takes "
                     "besides --out and --set (each passed to run() as the keyword of its "
                     "dest, when given)",
    "COMMANDS": "dict command -> add_parser(subparsers, parents): commands of the case's "
                "own (`bondgraph COMMAND ...`); add_parser adds the sub-parser and sets "
                "its func(args) -> exit status",
    "VARIABLES": "dict name (or glob pattern) -> 'description [unit]' or (description, "
                 "unit): what the model's parameters, states, outputs, options and "
                 "metrics are (bondgraph.metadata): the labels of sweep plots, the units "
                 "and descriptions of an FMU",
    "default_out": "default_out(**options) -> str: the folder `bondgraph run` writes to "
                   "without --out (else out/NAME), e.g. one per cross-section",
}


@runtime_checkable
class CaseModule(Protocol):
    """What every registered case module provides."""

    def build(self, **options: Any) -> BondGraph:
        """The model's bond graph for the build ``options``.

        Parameters
        ----------
        **options
            Build options (the keys of the module's ``DEFAULTS``, when it has one).

        Returns
        -------
        BondGraph
        """

    def run(self, out_dir: str, t_end: float | None = None, **options: Any) -> dict:
        """Simulate, write figures and tables into ``out_dir``; return a summary.

        Parameters
        ----------
        out_dir : str
            Directory the figures and tables are written into.
        t_end : float, optional
            End time of the simulation [s] (default: the case's own).
        **options
            Build options, as for :meth:`build`.

        Returns
        -------
        dict
            The run's summary.
        """


_REGISTRY: dict[str, str] = {}


def registered() -> dict[str, str]:
    """The registered case studies: name -> module name (read once per process).

    Returns
    -------
    dict
    """
    if not _REGISTRY:
        from importlib.metadata import entry_points
        for ep in entry_points(group=GROUP):
            _REGISTRY.setdefault(ep.name, ep.value.partition(":")[0])
    return dict(_REGISTRY)


def case_module(name: str) -> ModuleType:
    """The module of the registered case study ``name``.

    Parameters
    ----------
    name : str
        A registered name (``"case1"``).

    Returns
    -------
    module
        A :class:`CaseModule`.

    Raises
    ------
    ModelFileError
        When ``name`` is not registered, its module cannot be imported or
        lacks ``build`` or ``run``.
    """
    from .hints import did_you_mean
    cases = registered()
    if name not in cases:
        known = ", ".join(sorted(cases)) or "none: no installed distribution registers one"
        raise ModelFileError(
            f"model {name!r} is not a file, a registered case ({known}) or a "
            f"module:function factory{did_you_mean(name, cases)}")
    try:
        module = importlib.import_module(cases[name])
    except ModuleNotFoundError as exc:
        raise ModelFileError(f"case {name!r} is registered (module {cases[name]!r}) but "
                             f"cannot be imported: {exc}") from None
    if not isinstance(module, CaseModule):
        missing = [m for m in ("build", "run") if not callable(getattr(module, m, None))]
        raise ModelFileError(f"case {name!r} (module {cases[name]!r}) has no "
                             f"{' or '.join(missing)} function; a case module provides "
                             f"build(**options) and run(out_dir, t_end=None, **options)")
    return module


def feature(module: ModuleType, name: str) -> Any:
    """The optional member ``name`` (one of :data:`OPTIONAL`) of a case module, or None.

    Parameters
    ----------
    module : module
        A case module.
    name : str
        A key of :data:`OPTIONAL`.

    Returns
    -------
    object or None
        The member, when the module has it and it is of its kind (a dict for
        an upper-case name, else a callable).

    Raises
    ------
    KeyError
        When ``name`` is not a key of :data:`OPTIONAL`.
    """
    if name not in OPTIONAL:
        raise KeyError(f"{name!r} is not an optional member of a case module; "
                       f"expected one of {sorted(OPTIONAL)}")
    value = getattr(module, name, None)
    if name.isupper():
        return value if isinstance(value, dict) else None
    return value if callable(value) else None


def case_commands() -> dict[str, tuple[str, Any]]:
    """The commands the registered case modules add (their ``COMMANDS``):
    command -> (case name, ``add_parser``). A case module that cannot be
    imported adds none (``bondgraph run`` of it says why).

    Returns
    -------
    dict
    """
    out = {}
    for name in sorted(registered()):
        try:
            module = case_module(name)
        except ModelFileError:
            continue
        for command, add in (feature(module, "COMMANDS") or {}).items():
            if callable(add):
                out.setdefault(command, (name, add))
    return out
