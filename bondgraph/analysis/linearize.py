"""Linearisation at an operating point: ``A, B, C, D`` with names.

For the state equations ``dx/dt = F(t, x, u)`` and outputs ``y = Y(t, x, u)``
(through whatever stages the equations have: algebraic unknowns, the
mass-matrix stage of Lagrangian IC-fields), at ``(t₀, x₀, u₀)``::

    d(δx)/dt = A δx + B δu,     δy = C δx + D δu
    A = ∂F/∂x,  B = ∂F/∂u,  C = ∂Y/∂x,  D = ∂Y/∂u

exactly: the partial derivatives are symbolic and the stages are chained by
the implicit-function theorem (:mod:`bondgraph.analysis.staged`); no finite
differences. The point need not be an equilibrium: ``dx0 = F(t₀, x₀, u₀)`` is
kept (it is the drift of an affine model, and zero at an equilibrium found by
:func:`equilibrium`).

Example
-------
>>> from bondgraph_models.demo import msd
>>> from bondgraph import derive_equations
>>> lin = linearize(derive_equations(msd()), params={"I_mass": 2.0})
>>> lin.A.tolist()
[[-0.25, -4.0], [0.5, 0.0]]
>>> lin.output_names
('x',)
"""

from dataclasses import dataclass, field

import numpy as np

from ..exceptions import MissingDependencyError, MissingSymbolError, OperatingPointError
from .staged import staged_model, unknown_output_message

__all__ = ["linearize", "Linearization", "Modes", "BodeData", "equilibrium",
           "OperatingPoint", "modes"]


def _equations(model):
    from ..equations import derive_equations
    from ..state_equations import StateEquations
    if isinstance(model, StateEquations):
        return model
    if hasattr(model, "flatten"):
        return derive_equations(model)
    eqs = getattr(model, "equations", None)
    if isinstance(eqs, StateEquations):
        return eqs
    from ..exceptions import ParameterError
    raise ParameterError(f"cannot linearise {model!r}; expected a BondGraph, StateEquations "
                         f"or a numeric model")


def _default_outputs(eqs):
    """The graph's declared outputs, else the states."""
    flat = getattr(eqs.causality, "graph", None)
    declared = [n for n in getattr(flat, "outputs", {}) if n in eqs.outputs]
    return tuple(declared) if declared else eqs.state_names


def _resolve_outputs(eqs, outputs):
    if outputs is None:
        return _default_outputs(eqs)
    if isinstance(outputs, str):
        outputs = (outputs,)
    outputs = tuple(outputs)
    valid = set(eqs.state_names) | {"H"} | set(eqs.outputs)
    bad = [n for n in outputs if n not in valid]
    if bad:
        raise MissingSymbolError(unknown_output_message(eqs, bad[0]) if len(bad) == 1 else
                                 f"{unknown_output_message(eqs, bad[0])} (also unknown: "
                                 f"{bad[1:]})")
    return outputs


def _point(model, x0, u0, params, outputs, param_inputs=()):
    eqs = _equations(model)
    outputs = _resolve_outputs(eqs, outputs)
    param_inputs = (param_inputs,) if isinstance(param_inputs, str) else tuple(param_inputs)
    sm = staged_model(eqs, outputs, param_inputs)
    if isinstance(x0, OperatingPoint):
        if u0 is None:
            u0 = dict(zip(x0.input_names, x0.u.tolist()))
        params = x0.params if params is None else params
        x0 = x0.x
    p = sm.parameter_vector(params)
    x = sm.vector(x0, eqs.state_names, "state")
    if u0 is None:
        u0 = {}
    elif not isinstance(u0, dict) and len(np.atleast_1d(u0)) == len(eqs.input_names):
        u0 = dict(zip(eqs.input_names, np.atleast_1d(u0)))     # the model's inputs only
    if isinstance(u0, dict):
        # Parameter-inputs default to the parameter's value.
        u0 = dict(u0)
        for n, i in zip(sm.param_inputs, sm._param_index):
            u0.setdefault(n, p[i])
    u = sm.vector(u0, sm.input_names, "input")
    return eqs, sm, x, u, p


def linearize(equations, x0=None, u0=None, params=None, outputs=None, t0=0.0,
              param_inputs=()):
    """Linearise a model at an operating point.

    Parameters
    ----------
    equations : StateEquations or BondGraph
    x0 : dict, sequence, OperatingPoint or None
        The state (by name; missing states are 0), or an operating point from
        :func:`equilibrium` (then its inputs and parameters are the defaults
        of ``u0`` and ``params``). None: all states 0.
    u0 : dict, sequence or None
        Input values (missing: 0).
    params : dict, optional
        Parameter values overriding the defaults.
    outputs : sequence of str, optional
        Output names: states, ``"H"`` (stored energy) or names in
        ``equations.outputs``. Default: the graph's declared outputs, or the
        states when it declares none.
    t0 : float
        Time of the operating point [s] (for models with explicit time).
    param_inputs : sequence of str
        Parameters to treat as inputs (after the model's own inputs), e.g. the
        value ``e_F`` of a constant source ``Se("F", 2.0)``: they get columns
        of ``B`` and ``D``; their operating value is the parameter's unless
        ``u0`` gives one.

    Returns
    -------
    Linearization

    Raises
    ------
    MissingSymbolError
        An unknown output, state, input or parameter name (the message lists
        the valid ones).
    OperatingPointError
        The mass matrix is singular or not positive definite at ``x0``, or
        Newton on an algebraic loop fails there.
    UnsupportedModelError
        The equations have a stage this function does not handle.
    """
    eqs, sm, x, u, p = _point(equations, x0, u0, params, outputs, param_inputs)
    out = sm.evaluate(float(t0), x, u, p)
    pnames = eqs.parameter_names
    p = p.copy()
    p[sm._param_index] = u[len(eqs.inputs):]
    return Linearization(
        name=eqs.name, A=out["A"], B=out["B"], C=out["C"], D=out["D"],
        state_names=eqs.state_names, input_names=sm.input_names,
        output_names=sm.output_names, x0=x, u0=u, y0=out["y"], dx0=out["f"],
        t0=float(t0), params=dict(zip(pnames, p.tolist())))


def _readonly(a):
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Linearization:
    """A linear state-space model at an operating point (see the module docstring).

    Attributes
    ----------
    name : str
        The model's name.
    A, B, C, D : ndarray
        ``(n, n)``, ``(n, m)``, ``(k, n)``, ``(k, m)``, read-only.
    state_names, input_names, output_names : tuple of str
    x0, u0, y0 : ndarray
        The operating point and the outputs there.
    dx0 : ndarray
        ``dx/dt`` at the point (zero at an equilibrium).
    t0 : float
    params : dict
        The parameter values used, by name.
    """
    name: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple
    input_names: tuple
    output_names: tuple
    x0: np.ndarray
    u0: np.ndarray
    y0: np.ndarray
    dx0: np.ndarray
    t0: float = 0.0
    params: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        for name in ("A", "B", "C", "D", "x0", "u0", "y0", "dx0"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    # -- views -------------------------------------------------------------------------
    @property
    def is_equilibrium(self):
        """True when ``dx0`` vanishes (to 1e-9 of the state's scale)."""
        scale = 1.0 + np.abs(self.x0)
        return bool(np.all(np.abs(self.dx0) <= 1e-9 * scale))

    @property
    def eigenvalues(self):
        """Eigenvalues of ``A``, sorted by magnitude."""
        w = np.linalg.eigvals(self.A) if self.A.size else np.zeros(0, dtype=complex)
        return w[np.argsort(np.abs(w), kind="stable")]

    def modes(self):
        """Natural frequencies, damping ratios and shapes of ``A`` (see :func:`modes`)."""
        return modes(self.A, self.state_names)

    def _index(self, names, name, what):
        if isinstance(name, (int, np.integer)):
            if not 0 <= int(name) < len(names):
                raise MissingSymbolError(f"'{self.name}': {what} index {name} out of range "
                                         f"(0..{len(names) - 1})")
            return int(name)
        if name not in names:
            raise MissingSymbolError(f"'{self.name}' has no {what} '{name}'; its {what}s are "
                                     f"{list(names)}")
        return names.index(name)

    # -- conversions -------------------------------------------------------------------
    def to_scipy(self):
        """:class:`scipy.signal.StateSpace` (continuous time)."""
        from scipy.signal import StateSpace
        return StateSpace(*self._matrices())

    def _matrices(self):
        # scipy and python-control want at least one input and output column.
        n = len(self.state_names)
        B = self.B if self.B.shape[1] else np.zeros((n, 0))
        return np.array(self.A), np.array(B), np.array(self.C), np.array(self.D)

    def to_control(self):
        """``control.StateSpace`` with the state, input and output names.

        Raises MissingDependencyError when python-control is not installed
        (``pip install "bondgraph-drillstring[control]"``).
        """
        if not self.input_names:
            from ..exceptions import UnsupportedModelError
            raise UnsupportedModelError(
                f"'{self.name}' has no inputs, and python-control cannot hold a state-space "
                f"model without any; linearise with param_inputs=[...] (e.g. a source's "
                f"value) to give it inputs")
        try:
            import control
        except ImportError:
            raise MissingDependencyError(
                "Linearization.to_control() needs python-control; install it with "
                "pip install \"bondgraph-drillstring[control]\" (or pip install control)") \
                from None
        return control.ss(*self._matrices(), states=list(self.state_names),
                          inputs=list(self.input_names), outputs=list(self.output_names),
                          name=self.name)

    def transfer_function(self, input, output):
        """The SISO transfer function from ``input`` to ``output``
        (:class:`scipy.signal.TransferFunction`).

        Parameters
        ----------
        input, output : str or int
            An input and an output, by name or index.
        """
        from scipy.signal import TransferFunction, ss2tf
        i = self._index(self.input_names, input, "input")
        k = self._index(self.output_names, output, "output")
        num, den = ss2tf(np.array(self.A), np.array(self.B[:, i:i + 1]),
                         np.array(self.C[k:k + 1, :]), np.array(self.D[k:k + 1, i:i + 1]))
        num = np.atleast_1d(np.squeeze(num))
        # Leading coefficients that are rounding noise (ss2tf forms the
        # numerator as a difference of characteristic polynomials).
        tiny = 1e-12 * max(np.abs(num).max(), np.abs(den).max())
        nz = np.nonzero(np.abs(num) > tiny)[0]
        num = num[nz[0]:] if nz.size else np.zeros(1)
        return TransferFunction(num, den)

    def frequency_response(self, input, output, omega):
        """``G(jω) = C (jωI − A)⁻¹ B + D`` for one input and output, at ``omega`` [rad/s]
        (solved directly, not through polynomials).

        Parameters
        ----------
        input, output : str or int
            An input and an output, by name or index.
        omega : float or array_like
            Frequencies [rad/s].

        Returns
        -------
        ndarray of complex
            ``G(jω)``, one value per frequency.
        """
        i = self._index(self.input_names, input, "input")
        k = self._index(self.output_names, output, "output")
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        n = len(self.state_names)
        b, c = self.B[:, i], self.C[k, :]
        out = np.empty(omega.size, dtype=complex)
        eye = np.eye(n)
        for j, w in enumerate(omega):
            out[j] = (c @ np.linalg.solve(1j * w * eye - self.A, b) if n else 0.0) \
                + self.D[k, i]
        return out

    def bode(self, input, output, omega=None, points=400):
        """Bode data from ``input`` to ``output``.

        Parameters
        ----------
        input, output : str or int
            An input and an output, by name or index.
        omega : array_like, optional
            Frequencies [rad/s]; default ``points`` log-spaced frequencies two
            decades either side of the nonzero eigenvalue magnitudes.
        points : int
            The number of default frequencies.

        Returns
        -------
        BodeData
        """
        if omega is None:
            mags = np.abs(self.eigenvalues)
            mags = mags[mags > 1e-12]
            lo, hi = (mags.min(), mags.max()) if mags.size else (1.0, 1.0)
            omega = np.logspace(np.log10(lo) - 2, np.log10(hi) + 2, points)
        omega = np.asarray(omega, dtype=float)
        G = self.frequency_response(input, output, omega)
        return BodeData(omega=omega, response=G, input=str(input), output=str(output))

    def __repr__(self):
        # A summary: A alone is n x n (1296 numbers for the 18-DOF string).
        def few(names):
            return ", ".join(names[:4]) + (", ..." if len(names) > 4 else "")
        n, m, k = len(self.state_names), len(self.input_names), len(self.output_names)
        text = (f"Linearization({self.name!r} at t = {self.t0:g}: {n} states "
                f"({few(self.state_names)}), {m} inputs ({few(self.input_names)}), {k} "
                f"outputs ({few(self.output_names)})")
        if n:
            lam = np.linalg.eigvals(self.A)
            text += (f"; Re(eigenvalues) in [{lam.real.min():.4g}, {lam.real.max():.4g}], "
                     f"|dx/dt| at the point {np.max(np.abs(self.dx0)):.3g}")
        return text + ")"

    def __str__(self):
        n, m, k = len(self.state_names), len(self.input_names), len(self.output_names)
        eq = "an equilibrium" if self.is_equilibrium else "not an equilibrium"
        return (f"linearisation of '{self.name}' at t = {self.t0:g} ({eq}): {n} states, "
                f"{m} inputs, {k} outputs")


@dataclass(frozen=True)
class BodeData:
    """Frequency response ``G(jω)`` of one input–output pair.

    Attributes
    ----------
    omega : ndarray
        Frequencies [rad/s].
    response : ndarray of complex
    input, output : str
    """
    omega: np.ndarray
    response: np.ndarray
    input: str
    output: str

    @property
    def magnitude(self):
        """``|G(jω)|``."""
        return np.abs(self.response)

    @property
    def magnitude_db(self):
        """``20 log10 |G(jω)|`` [dB] (``-inf`` where ``G`` vanishes)."""
        with np.errstate(divide="ignore"):
            return 20.0 * np.log10(np.abs(self.response))

    @property
    def phase_deg(self):
        """Unwrapped phase [degrees]."""
        return np.degrees(np.unwrap(np.angle(self.response)))

    def plot(self, path=None, title=None):
        """Magnitude and phase against frequency (a matplotlib ``Figure``).

        Parameters
        ----------
        path : str or os.PathLike, optional
            Where to save the figure (the format from its extension).
        title : str, optional
            Default ``"input → output"``.
        """
        # A Figure without pyplot: no backend is chosen or changed.
        from matplotlib.figure import Figure
        fig = Figure(figsize=(7, 6))
        a1, a2 = fig.subplots(2, 1, sharex=True)
        a1.semilogx(self.omega, self.magnitude_db)
        a1.set_ylabel("magnitude [dB]")
        a2.semilogx(self.omega, self.phase_deg)
        a2.set_ylabel("phase [deg]")
        a2.set_xlabel("ω [rad/s]")
        a1.set_title(title or f"{self.input} → {self.output}")
        for a in (a1, a2):
            a.grid(True, which="both", alpha=0.3)
        if path is not None:
            from ..plotting import save_figure
            save_figure(fig, path)
        return fig

    def __repr__(self):
        # A summary: the arrays hold hundreds of points.
        n = int(np.size(self.omega))
        text = f"BodeData({self.input!r} -> {self.output!r}, {n} frequencies"
        if n:
            mag = np.abs(np.asarray(self.response)).ravel()
            omega = np.asarray(self.omega, dtype=float).ravel()
            peak = int(np.nanargmax(mag)) if np.any(np.isfinite(mag)) else 0
            text += (f" in [{omega.min():.4g}, {omega.max():.4g}] rad/s, |G| in "
                     f"[{np.nanmin(mag):.4g}, {np.nanmax(mag):.4g}], peak at "
                     f"{omega[peak]:.4g} rad/s")
        return text + ")"


@dataclass(frozen=True)
class Modes:
    """Eigen-decomposition of a state matrix, one entry per eigenvalue.

    Attributes
    ----------
    eigenvalues : ndarray of complex
        Sorted by natural frequency, then by imaginary part.
    natural_frequency : ndarray
        ``ω_n = |λ|`` [rad/s].
    damping_ratio : ndarray
        ``ζ = −Re λ / |λ|`` (1 for a zero eigenvalue by convention: no oscillation).
    damped_frequency : ndarray
        ``|Im λ|`` [rad/s].
    vectors : ndarray
        Right eigenvectors, one column per eigenvalue.
    state_names : tuple
    """
    eigenvalues: np.ndarray
    natural_frequency: np.ndarray
    damping_ratio: np.ndarray
    damped_frequency: np.ndarray
    vectors: np.ndarray
    state_names: tuple

    def dominant_state(self, k):
        """The state with the largest share of a mode (by ``|eigenvector entry|``).

        Parameters
        ----------
        k : int
            The mode's index (in the order of :attr:`eigenvalues`).
        """
        return self.state_names[int(np.argmax(np.abs(self.vectors[:, k])))]

    def oscillatory(self, min_frequency=0.0):
        """Indices of the modes with ``Im λ > 0`` (one of each conjugate pair)
        and ``ω_n > min_frequency``.

        Parameters
        ----------
        min_frequency : float
            Natural frequency [rad/s] the modes must exceed.
        """
        return np.nonzero((self.eigenvalues.imag > 0) &
                          (self.natural_frequency > min_frequency))[0]

    def __repr__(self):
        # A summary: the eigenvectors alone are n x n.
        n = len(self.eigenvalues)
        names = ", ".join(self.state_names[:4]) + (", ..." if len(self.state_names) > 4 else "")
        text = f"Modes({n} eigenvalues of the states ({names})"
        if n:
            wn, zeta = self.natural_frequency, self.damping_ratio
            unstable = int(np.count_nonzero(self.eigenvalues.real > 0))
            pairs = len(self.oscillatory())
            text += (f", omega_n in [{wn.min():.4g}, {wn.max():.4g}] rad/s, damping ratio in "
                     f"[{zeta.min():.4g}, {zeta.max():.4g}], {pairs} oscillatory "
                     f"pair{'s' * (pairs != 1)}, {unstable} unstable")
        return text + ")"


def modes(A, state_names=None):
    """Modes of the state matrix ``A``: natural frequencies, damping ratios, shapes.

    Parameters
    ----------
    A : (n, n) array
    state_names : sequence of str, optional

    Returns
    -------
    Modes
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    names = tuple(state_names) if state_names is not None else tuple(f"x{i}" for i in range(n))
    w, V = np.linalg.eig(A) if n else (np.zeros(0, dtype=complex), np.zeros((0, 0)))
    wn = np.abs(w)
    order = np.lexsort((w.imag, wn))
    w, V, wn = w[order], V[:, order], wn[order]
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(wn > 0, -w.real / np.where(wn > 0, wn, 1.0), 1.0)
    return Modes(eigenvalues=w, natural_frequency=wn, damping_ratio=zeta,
                 damped_frequency=np.abs(w.imag), vectors=V, state_names=names)


# -- equilibrium ---------------------------------------------------------------------------
@dataclass(frozen=True)
class OperatingPoint:
    """An operating point found by :func:`equilibrium`.

    Attributes
    ----------
    x, u : ndarray
        States and inputs (in the equations' order).
    state_names, input_names : tuple
    params : dict
    rates : ndarray
        ``dx/dt`` there (zero but for the rates asked for).
    residual : float
        Max-norm of ``dx/dt − rates``, scaled by the states.
    iterations : int
    """
    x: np.ndarray
    u: np.ndarray
    state_names: tuple
    input_names: tuple
    params: dict
    rates: np.ndarray
    residual: float
    iterations: int

    def state(self, name):
        """The value of a state at the point.

        Parameters
        ----------
        name : str
            The state's name (one of :attr:`state_names`).
        """
        return float(self.x[self.state_names.index(name)])

    def as_dict(self):
        """States and inputs by name."""
        out = dict(zip(self.state_names, self.x.tolist()))
        out.update(zip(self.input_names, self.u.tolist()))
        return out

    def __repr__(self):
        n, m = len(self.state_names), len(self.input_names)
        span = f", states in [{np.min(self.x):.4g}, {np.max(self.x):.4g}]" if n else ""
        return (f"OperatingPoint({n} states, {m} inputs{span}; residual {self.residual:.3g} "
                f"after {self.iterations} iterations)")


def _newton_step(J, F):
    """The least-squares, minimum-norm ``dx`` of ``J dx = -F`` after equilibrating
    rows and columns: a model's rates mix units (m/s, N, N m) and its states
    too (m, kg m/s), and without scaling the rank cut-off of the solve would
    drop well-determined directions whose entries are merely small (a stiff
    string's lateral rates against its rock contact: singular values 1e-8 of
    the largest)."""
    if not J.size:
        return np.zeros(J.shape[1])
    rows = np.max(np.abs(J), axis=1)
    rows = np.where(rows > 0, 1.0 / np.where(rows > 0, rows, 1.0), 1.0)
    Js = J * rows[:, None]
    cols = np.max(np.abs(Js), axis=0)
    cols = np.where(cols > 0, 1.0 / np.where(cols > 0, cols, 1.0), 1.0)
    y = np.linalg.lstsq(Js * cols[None, :], -F * rows, rcond=1e-12)[0]
    return y * cols


def equilibrium(equations, x0=None, u0=None, params=None, hold=(), free_inputs=(),
                rates=None, t0=0.0, tol=1e-10, max_iter=50):
    """Solve ``dx/dt = rates`` (zero by default) for the states by Newton.

    Parameters
    ----------
    equations : StateEquations or BondGraph
    x0, u0 : dict or sequence, optional
        Initial guess of the states; the inputs (held unless named in
        ``free_inputs``).
    params : dict, optional
    hold : sequence of str
        States kept at their value in ``x0``.
    free_inputs : sequence of str
        Inputs solved for as well (trim), starting from ``u0``.
    rates : dict, optional
        ``{state: required dx/dt}``: a steady motion instead of rest (a
        relative equilibrium: e.g. steady rotation ``{"q_theta": 5.0}`` with
        ``q_theta`` held).
    t0 : float
        Time [s] the rates are evaluated at (for models with explicit time).
    tol : float
        Convergence when the Newton step is below ``tol·(1 + |x|)`` and the
        residual below ``tol·(1 + |rate|)`` scaled by the state rates' size.
    max_iter : int

    Returns
    -------
    OperatingPoint

    Notes
    -----
    The Jacobian is exact (:func:`linearize`'s). When it is rank deficient
    (cyclic coordinates, more equations than unknowns) the step is the
    least-squares, minimum-norm one, so coordinates nothing depends on stay
    where the guess put them.

    Raises
    ------
    OperatingPointError
        No convergence; the message gives the residual and the worst state.
    """
    eqs = _equations(equations)
    sm = staged_model(eqs, ())
    p = sm.parameter_vector(params)
    x = sm.vector(x0, eqs.state_names, "state").copy()
    u = sm.vector(u0, eqs.input_names, "input").copy()
    for names, valid, what in ((hold, eqs.state_names, "state"),
                               (free_inputs, eqs.input_names, "input")):
        bad = [n for n in names if n not in valid]
        if bad:
            raise MissingSymbolError(f"'{eqs.name}' has no {what}(s) {bad}; its {what}s are "
                                     f"{list(valid)}")
    target = sm.vector(rates or {}, eqs.state_names, "state")
    free_x = [i for i, n in enumerate(eqs.state_names) if n not in set(hold)]
    free_u = [eqs.input_names.index(n) for n in free_inputs]
    t0 = float(t0)
    res_norm = np.inf
    for it in range(1, max_iter + 1):
        out = sm.evaluate(t0, x, u, p)
        F = out["f"] - target
        J = np.hstack([out["A"][:, free_x], out["B"][:, free_u]])
        scale = 1.0 + np.abs(target) + np.abs(x)
        res_norm = float(np.max(np.abs(F) / scale)) if F.size else 0.0
        step = _newton_step(J, F)
        dx, du = step[:len(free_x)], step[len(free_x):]
        x[free_x] += dx
        u[free_u] += du
        small = np.all(np.abs(dx) <= tol * (1.0 + np.abs(x[free_x]))) and \
            np.all(np.abs(du) <= tol * (1.0 + np.abs(u[free_u])))
        if small and res_norm <= max(tol, 1e-8):
            out = sm.evaluate(t0, x, u, p)
            return OperatingPoint(x=x, u=u, state_names=eqs.state_names,
                                  input_names=eqs.input_names,
                                  params=dict(zip(eqs.parameter_names, p.tolist())),
                                  rates=out["f"], residual=res_norm, iterations=it)
    worst = eqs.state_names[int(np.argmax(np.abs(F) / scale))] if F.size else None
    raise OperatingPointError(
        f"'{eqs.name}': no equilibrium found in {max_iter} Newton iterations (scaled "
        f"residual {res_norm:.3g}, largest in d{worst}/dt); try a better guess x0, hold "
        f"states that have no restoring force, or free inputs")
