"""``simulate``: a thin wrapper around :func:`scipy.integrate.solve_ivp`.

Solver options pass through unchanged; a failed integration raises
:class:`~bondgraph.exceptions.SimulationError` (unless ``raise_on_failure`` is
False); results are indexed by state, output or ``"H"``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .exceptions import ParameterError, SimulationError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["simulate", "SimulationResult"]


@dataclass(frozen=True)
class SimulationResult:
    """A simulated trajectory.

    ``result["p_J1"]`` is a state, ``result["H"]`` the stored energy and
    ``result["e_R1"]`` an output, all as arrays over ``result.t``.

    Attributes
    ----------
    t : numpy.ndarray
        Times [s], shape ``(n_t,)``.
    x : numpy.ndarray
        States, shape ``(n_states, n_t)``, rows in ``state_names`` order.
    state_names : tuple of str
    success : bool
    message : str
        The solver's message.
    nfev : int
        Right-hand side evaluations.
    model : NumericModel
        The model simulated (outputs are evaluated with it).
    parameters : numpy.ndarray
        The parameter vector used.
    inputs : callable
        ``u(t)``, the input vector function used.
    solver : object
        The solver's own result (``solver.path`` tells which loop ran).
    """
    t: np.ndarray
    x: np.ndarray
    state_names: tuple
    success: bool
    message: str
    nfev: int
    model: object = field(repr=False)
    parameters: np.ndarray = field(repr=False)
    inputs: object = field(repr=False)
    solver: object = field(repr=False, default=None)
    _cache: dict = field(repr=False, default_factory=dict)

    def __repr__(self):
        # Short: a notebook shows this for a bare ``result``; the arrays are
        # one attribute away.
        eqs = getattr(self.model, "equations", None)
        name = getattr(eqs, "name", "?")
        shown = ", ".join(self.state_names[:6])
        if len(self.state_names) > 6:
            shown += f", ... ({len(self.state_names) - 6} more)"
        n_out = len(getattr(eqs, "outputs", None) or ())
        out = f"; {n_out} outputs (bond variables and declared)" if n_out else ""
        span = f"t = {self.t[0]:g} .. {self.t[-1]:g} s" if self.t.size else "no time points"
        path = getattr(self.solver, "path", "")
        status = "success" if self.success else f"failed: {self.message}"
        return (f"<SimulationResult of '{name}': {span} ({self.t.size} points); "
                f"x {self.x.shape[0]}x{self.x.shape[1] if self.x.ndim > 1 else 0}: "
                f"{shown}{out}; {status}, {self.nfev} RHS evaluations"
                f"{f' ({path})' if path else ''}>")

    def __getitem__(self, name):
        if name in self.state_names:
            return self.x[self.state_names.index(name)]
        if name not in self._cache:
            self._cache.update(self.model.evaluate([name], self.t, self.x, self.inputs,
                                                   self.parameters))
        return self._cache[name]

    def evaluate(self, names: Sequence[str]) -> dict:
        """Several outputs at once (one generated function for all).

        Parameters
        ----------
        names : sequence of str
            States, outputs or ``"H"``.

        Returns
        -------
        dict
            Name -> array over ``t``.
        """
        todo = [n for n in names if n not in self._cache and n not in self.state_names]
        if todo:
            self._cache.update(self.model.evaluate(todo, self.t, self.x, self.inputs,
                                                   self.parameters))
        return {n: self[n] for n in names}

    @property
    def energy(self):
        """Stored energy H along the trajectory."""
        return self["H"]

    def to_dict(self) -> dict:
        """States and time as a dict of arrays."""
        out = {"t": self.t}
        out.update({n: self.x[i] for i, n in enumerate(self.state_names)})
        return out


def simulate(model: object, t_span: tuple[float, float],
             x0: dict | Sequence[float] | None = None, inputs: dict | None = None,
             params: dict | None = None, method: str = "RK45",
             t_eval: Sequence[float] | None = None,
             rtol: float = 1e-6, atol: float = 1e-9, raise_on_failure: bool = True,
             backend: str = "numpy", solver: str = "auto", **options) -> SimulationResult:
    """Integrate a model over ``t_span``.

    Parameters
    ----------
    model : BondGraph, StateEquations or NumericModel
        Graphs are turned into equations and a numeric model first.
    t_span : (float, float)
    x0 : dict or sequence, optional
        Initial state, by state name (missing ones 0) or in state order.
    inputs : dict, optional
        Input name -> number or function of time (or, on the compiled
        backend, a table ``(t_k, u_k)``). An input whose time derivative the
        equations use (:attr:`StateEquations.input_derivatives`) may be given
        as a pair ``(u, du)`` of functions of time; its derivative input may
        also be given by name, and is 0 when the input is a constant.
    params : dict, optional
        Parameter name -> value, overriding the defaults.
    method, t_eval, rtol, atol, **options
        Passed to :func:`scipy.integrate.solve_ivp`.
    raise_on_failure : bool
        Raise SimulationError when the solver fails (default); else return the
        partial result with ``success=False``.
    backend : {"numpy", "compiled"}
        How the right-hand side is evaluated (see
        :data:`bondgraph.numeric.BACKENDS`). ``"compiled"`` generates C, and
        also supplies the analytic Jacobian to implicit methods (Radau, BDF,
        LSODA) unless ``jac`` is given.
    solver : {"auto", "scipy", "c"}
        Who runs the stepping loop. ``"auto"`` (default) runs it in C when the
        backend offers a C loop for ``method`` (the compiled backend: ``RK45``,
        the same algorithm and step control as scipy's), every input is a
        number or a table ``(t_k, u_k)`` and no option other than
        ``max_step``/``first_step`` is given; otherwise ``solve_ivp``.
        ``"scipy"`` always uses ``solve_ivp``; ``"c"`` requires the C loop and
        raises ParameterError, saying why, if it cannot be used.
        ``result.solver.path`` tells which ran.

    Returns
    -------
    SimulationResult
    """
    from .numeric.model import numeric_model
    num = _as_numeric(model, backend, numeric_model)
    p = num.parameter_vector(params)
    u = num.input_function(inputs)
    y0 = num.state_vector(x0)
    try:
        t0, t1 = (float(v) for v in t_span)
    except (TypeError, ValueError):
        raise ParameterError(f"t_span = {t_span!r}; expected (t0, t1)") from None
    if not t1 > t0:
        raise ParameterError(f"t_span = {t_span!r}; expected t1 > t0")
    if solver not in ("auto", "scipy", "c"):
        raise ParameterError(f"solver = {solver!r}; expected 'auto', 'scipy' or 'c'")
    use_c = False
    if solver != "scipy":
        if hasattr(num, "c_integration_possible"):
            use_c, why = num.c_integration_possible(method, inputs, options)
        else:
            why = f"the {getattr(num, 'backend', '?')!r} backend has no C loop"
        if solver == "c" and not use_c:
            raise ParameterError(f"solver='c' cannot be used: {why}")
    if use_c:
        sol = num.integrate((t0, t1), y0, p, inputs, method=method, t_eval=t_eval,
                            rtol=rtol, atol=atol, **options)
        return _result(sol, num, p, u, t0, t1, raise_on_failure)
    rhs = num.rhs
    if hasattr(num, "ode_function"):
        fun = num.ode_function(u, p)
    elif num.input_names:
        def fun(t, x):
            return rhs(t, x, u(t), p)
    else:
        u0 = np.empty(0)

        def fun(t, x):
            return rhs(t, x, u0, p)
    if "jac" not in options and method in ("Radau", "BDF", "LSODA") \
            and hasattr(num, "jacobian"):
        if hasattr(num, "ode_function"):
            options["jac"] = num.ode_function(u, p, jac=True)
        else:
            options["jac"] = lambda t, x: num.jacobian(t, x, u(t), p)
    # Imported here: scipy.integrate costs 0.3 s, which a warm start on the C
    # integrator path need not pay.
    from scipy.integrate import solve_ivp
    try:
        sol = solve_ivp(fun, (t0, t1), y0, method=method, t_eval=t_eval, rtol=rtol,
                        atol=atol, **options)
    except SimulationError:
        raise
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        raise SimulationError(f"simulating '{num.equations.name}' failed: {exc}") from exc
    sol.path = f"solve_ivp {method}"
    return _result(sol, num, p, u, t0, t1, raise_on_failure)


def _result(sol, num, p, u, t0, t1, raise_on_failure):
    if not sol.success and raise_on_failure:
        reached = getattr(sol, "t_last", None)
        if reached is None:
            reached = sol.t[-1] if len(sol.t) else t0     # solve_ivp: [] if no t_eval reached
        raise SimulationError(f"simulating '{num.equations.name}' failed at t = {reached:g} "
                              f"(of {t1:g}): {sol.message}")
    return SimulationResult(t=sol.t, x=sol.y, state_names=num.state_names,
                            success=bool(sol.success), message=str(sol.message),
                            nfev=int(sol.nfev), model=num, parameters=p, inputs=u,
                            solver=sol)


def _as_numeric(model, backend, numeric_model):
    from .equations import StateEquations, derive_equations
    if isinstance(model, StateEquations):
        return numeric_model(model, backend)
    if hasattr(model, "flatten"):
        return numeric_model(derive_equations(model), backend)
    if hasattr(model, "rhs") and hasattr(model, "parameter_vector"):
        return model
    raise ParameterError(f"cannot simulate {model!r}; expected a BondGraph, "
                         f"StateEquations or NumericModel")
