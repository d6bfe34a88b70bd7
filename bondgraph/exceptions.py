"""The library's exceptions: one root, and subclasses that also subclass
the builtin exception that fits, so callers may catch either.

    BondGraphError
    ├── ValidationError (ValueError)       structural problems, reported all at once
    │   └── InvalidPortError (KeyError)    an unknown element or port name
    ├── ParameterError (ValueError)        a bad parameter value given to an element
    ├── CausalityConflictError             two sources (or constraints) fight over one bond
    ├── UnresolvableError                  an algebraic loop or dependent storage that
    │                                      cannot be resolved exactly, nor implicitly
    ├── MissingSymbolError (KeyError)      a symbol without a value or a declaration
    ├── SimulationError (RuntimeError)     the integrator failed
    ├── CacheError                         a model-cache entry that cannot be used
    ├── ModelFileError (ValueError)        a malformed or unsafe model file
    └── MissingDependencyError (ImportError) an optional dependency is not installed
"""

__all__ = [
    "BondGraphError",
    "ValidationError",
    "InvalidPortError",
    "ParameterError",
    "CausalityConflictError",
    "UnresolvableError",
    "MissingSymbolError",
    "SimulationError",
    "CacheError",
    "ModelFileError",
    "MissingDependencyError",
]


class BondGraphError(Exception):
    """Root of every exception raised by the library."""


class ValidationError(BondGraphError, ValueError):
    """The graph is structurally invalid.

    ``problems`` lists every problem found, one readable line each, so that a
    user can fix them all in one pass.
    """

    def __init__(self, problems, header="the bond graph is invalid"):
        if isinstance(problems, str):
            problems = [problems]
        self.problems = list(problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{header} ({len(self.problems)} problem"
                         f"{'s' if len(self.problems) != 1 else ''}):\n{lines}")


class InvalidPortError(BondGraphError, KeyError):
    """An element or port name that does not exist."""

    def __str__(self):  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class ParameterError(BondGraphError, ValueError):
    """A parameter has an invalid value (names the parameter, the value given and
    what was expected)."""


class CausalityConflictError(BondGraphError):
    """Causality cannot be assigned without a conflict.

    ``conflicts`` is a list of ``(bond_or_element, [names of the elements that
    impose conflicting causality])``.
    """

    def __init__(self, message, conflicts=()):
        self.conflicts = list(conflicts)
        super().__init__(message)


class UnresolvableError(BondGraphError):
    """A loop or dependent storage that the equation step cannot resolve.

    ``elements`` names the elements involved.
    """

    def __init__(self, message, elements=()):
        self.elements = list(elements)
        super().__init__(message)


class MissingSymbolError(BondGraphError, KeyError):
    """A symbol that is neither a state, an input nor a parameter with a value."""

    def __str__(self):
        return str(self.args[0]) if self.args else ""


class SimulationError(BondGraphError, RuntimeError):
    """The numerical integration failed; carries the solver's message.

    ``status`` is the solver's status code (``-1`` step size too small, ``-4`` a
    state left the finite range, ...), ``t`` the time reached and ``state`` the
    state that left the finite range, each None when not known.
    """

    def __init__(self, message, status=None, t=None, state=None):
        super().__init__(message)
        self.status, self.t, self.state = status, t, state


class CacheError(BondGraphError):
    """A model-cache entry is corrupt or stale."""


class ModelFileError(BondGraphError, ValueError):
    """A model file (or model specification) that cannot be read: malformed,
    truncated, of another version, or with an expression outside the safe
    subset; the message names the offending entry."""


class MissingDependencyError(BondGraphError, ImportError):
    """An optional dependency needed for the requested feature is not installed;
    the message says what to install."""
