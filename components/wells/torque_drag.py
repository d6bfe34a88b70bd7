"""Soft-string torque and drag: axial force, torque and side force along a string
lying in a 3-D well path, integrated element by element from the bit to the surface.

The model (Johancsik, Friesen & Dawson 1984, SPE-11380; in vector form as in
Aadnøy, Fazaeli & Hareland 2010, *A 3D analytical model for wellbore friction*,
JCPT 49(10), and Aadnøy, *Mechanics of Drilling*, 2006): the string is a cable
(no bending stiffness) in continuous contact with the wall. Along the path
(``s`` the MD, ``t`` the unit tangent down the hole, ``kappa = dt/ds`` the curvature
vector, ``T`` the effective tension, positive in tension, ``w`` the buoyed weight
per length) the wall's normal force per length is::

    n = | T kappa + w (e_z - (e_z . t) t) |,

and the string's equilibrium along its axis and about it reads::

    dT/ds = w cos I - mu n u_a,        dM/ds = mu n r u_t,

with ``(u_a, u_t)`` the direction of the contact point's slip velocity (axial speed
``v_a``, positive into the hole, and surface speed ``omega r``, ``r = OD/2``):
tripping out ``u_a = -1`` (the friction adds to the tension), tripping in ``+1``, pure
rotation ``u_t = 1`` (no axial friction), and both together split as
``(v_a, omega r) / |(v_a, omega r)|`` (Aadnøy's combined motion).

Split into the vertical plane and across it, the element form of ``n h`` is
Johancsik's ``N = sqrt((T Delta A sin I)^2 + (T Delta I + w h sin I)^2)`` (to second
order in the element's dogleg), provided ``Delta I`` is the inclination's change
*going up* the element (``I_top - I_bot``): in a build the tension pulls the pipe to
the high side and the weight to the low side, and they subtract (where key seats
form); in a drop they add. The vector form needs no sign convention.

Discretisation, element by element from the bit up (nodes at every survey station
and section boundary, so an element lies on one minimum-curvature arc): the weight's
axial part exactly, ``w Delta TVD`` (the integral of ``w cos I`` over the arc); the
side force at the element's middle, ``N = |T_mid beta b + w h (e_z - (e_z . t) t)|``
with ``beta`` the element's dogleg, ``b`` the unit vector of ``t_bot - t_top`` and ``t``
the mid-arc tangent; ``T_mid = (T_top + T_bot) / 2``. That is the implicit midpoint
rule: a straight hole and a frictionless string are exact, and the capstan's error is
``mu^3 Delta alpha beta^2 / 12`` relative. The implicit equations are solved for the
whole string at once by a fixed-point (Picard) iteration, whose error after ``m``
sweeps is at most ``(mu Sum beta)^m / m!`` times the first (a Volterra recurrence),
with a per-element loop as the fallback.

Buoyancy: ``w = g (rho_s - rho_m) A`` per length (the layout's mud inside and
outside), so ``T`` is the *effective* tension of Lubinski (1950): the force that
governs buckling. The true (material) tension differs by the pressure-area terms,
which are not computed. The lumped BHA body of the layout is a point at the bit:
its buoyed weight adds its axial component, and its side force its friction.
The hook load is the axial force at MD 0 (without the travelling block's weight).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike

from bondgraph.checks import is_finite_number
from bondgraph.exceptions import ParameterError
from bondgraph_components.drillstring.layout import StringLayout, as_layout

from .hole import HoleSection, HoleSections, radial_clearance
from .trajectory import Trajectory, _norm

__all__ = ["OPERATIONS", "TorqueDragResult", "torque_and_drag", "DragChart", "drag_chart",
           "truncate_string"]

#: The operations, and the motion each implies (see :func:`torque_and_drag`).
OPERATIONS = ("trip_in", "trip_out", "rotate_off_bottom", "rotate_on_bottom", "slide")
_ON_BOTTOM = ("rotate_on_bottom", "slide")

#: Picard sweeps before the per-element loop takes over (never reached by a sane
#: survey: it needs mu x total dogleg of order 40 rad).
_MAX_SWEEPS = 200


@dataclass(frozen=True)
class TorqueDragResult:
    """Axial force, torque and side force along the string for one operation.

    Attributes
    ----------
    operation : str
        One of :data:`OPERATIONS`.
    md : ndarray (n + 1,)
        Node depths from the surface (0) to the bit [m].
    axial_force : ndarray (n + 1,)
        Effective axial force at the nodes [N], tension positive (at the bit node: just
        above the lumped BHA body).
    torque : ndarray (n + 1,)
        Torque at the nodes [N m].
    md_mid : ndarray (n,)
        Element midpoints [m].
    normal_force : ndarray (n,)
        Wall reaction on each element [N].
    side_force : ndarray (n,)
        ``normal_force / h`` [N/m].
    inclination : ndarray (n,)
        Mean inclination of each element [rad].
    friction : ndarray (n,)
        Friction factor of each element.
    weight_per_length, pipe_od, bending_stiffness, hole_diameter : ndarray (n,)
        Buoyed weight [N/m], OD [m], EI [N m^2] and hole diameter [m] per element.
    string_section, hole_section : ndarray of int (n,)
        Which string and hole section holds each element.
    hook_load, surface_torque : float
        ``axial_force[0]`` [N] and ``torque[0]`` [N m].
    max_side_force, max_side_force_md : float
        Largest side force per length [N/m] and the MD of its element [m].
    bit_depth, wob, bit_torque, overpull : float
        [m], [N], [N m], [N].
    string_names, hole_names : tuple of str
        Section names, for reports.
    sweeps : int
        Fixed-point sweeps used (0 when no axial friction).
    """

    operation: str
    md: np.ndarray
    axial_force: np.ndarray
    torque: np.ndarray
    md_mid: np.ndarray
    normal_force: np.ndarray
    side_force: np.ndarray
    inclination: np.ndarray
    friction: np.ndarray
    weight_per_length: np.ndarray
    pipe_od: np.ndarray
    bending_stiffness: np.ndarray
    hole_diameter: np.ndarray
    string_section: np.ndarray
    hole_section: np.ndarray
    bit_depth: float
    wob: float
    bit_torque: float
    overpull: float = 0.0
    string_names: tuple = ()
    hole_names: tuple = ()
    sweeps: int = 0
    hook_load: float = field(init=False)
    surface_torque: float = field(init=False)
    max_side_force: float = field(init=False)
    max_side_force_md: float = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "hook_load", float(self.axial_force[0]))
        object.__setattr__(self, "surface_torque", float(self.torque[0]))
        k = int(np.argmax(self.side_force))
        object.__setattr__(self, "max_side_force", float(self.side_force[k]))
        object.__setattr__(self, "max_side_force_md", float(self.md_mid[k]))

    @property
    def neutral_point(self) -> float | None:
        """The deepest MD where the axial force changes from tension above to
        compression below [m], or None when the string is in tension throughout."""
        f = self.axial_force
        below = np.flatnonzero((f[:-1] >= 0) & (f[1:] < 0))
        if not below.size:
            return None
        k = int(below[-1])
        return float(self.md[k] + (self.md[k + 1] - self.md[k]) * f[k] / (f[k] - f[k + 1]))

    def summary(self) -> dict:
        """The headline numbers as plain floats (for a summary file)."""
        return dict(operation=self.operation, hook_load=self.hook_load,
                    surface_torque=self.surface_torque, max_side_force=self.max_side_force,
                    max_side_force_md=self.max_side_force_md, bit_depth=self.bit_depth,
                    wob=self.wob, bit_torque=self.bit_torque,
                    neutral_point=self.neutral_point)


# -- checks ---------------------------------------------------------------------------
def _value(name, value, *, low=0.0, strict=False, unit=""):
    if not is_finite_number(value) or (value <= low if strict else value < low):
        raise ParameterError(f"torque and drag: {name}={value!r}; expected a finite number "
                             f"{'>' if strict else '>='} {low:g}{' ' + unit if unit else ''}")
    return float(value)


def _motion(operation, block_speed, rpm):
    """``(axial speed [m/s] into the hole, spin [rad/s])`` of the operation, with the
    magnitudes only as far as they matter (the friction's direction)."""
    if operation not in OPERATIONS:
        raise ParameterError(f"torque and drag: operation={operation!r}; expected one of "
                             f"{OPERATIONS}")
    v = None if block_speed is None else _value("block_speed", block_speed, unit="m/s")
    w = None if rpm is None else _value("rpm", rpm, unit="rev/min") * math.pi / 30.0
    if operation in ("trip_in", "trip_out", "slide"):
        if v == 0:
            raise ParameterError(f"torque and drag: block_speed=0 with operation "
                                 f"{operation!r}; expected a speed > 0 (the string moves)")
        if operation == "slide" and w:
            raise ParameterError(f"torque and drag: rpm={rpm!r} with operation 'slide'; "
                                 f"expected 0 (sliding does not rotate the string; use "
                                 f"'rotate_on_bottom' with block_speed for both)")
        if w and v is None:
            raise ParameterError(f"torque and drag: rpm={rpm!r} with operation "
                                 f"{operation!r} needs block_speed (the axial speed) to split "
                                 f"the friction between drag and torque")
        sign = -1.0 if operation == "trip_out" else 1.0
        return sign * (1.0 if v is None else v), (w or 0.0)
    if w == 0:
        raise ParameterError(f"torque and drag: rpm=0 with operation {operation!r}; expected "
                             f"a speed > 0 (the string rotates)")
    if operation == "rotate_off_bottom" and v:
        raise ParameterError(f"torque and drag: block_speed={block_speed!r} with "
                             f"'rotate_off_bottom'; expected 0 (use 'trip_in' or 'trip_out' "
                             f"with rpm for reaming)")
    if v and w is None:
        raise ParameterError(f"torque and drag: block_speed={block_speed!r} with operation "
                             f"{operation!r} needs rpm to split the friction")
    return (v or 0.0), (1.0 if w is None else w)


def _hole(hole):
    if isinstance(hole, HoleSections):
        return hole
    if isinstance(hole, HoleSection):
        return HoleSections([hole])
    return HoleSections(hole)


# -- geometry of the elements ---------------------------------------------------------
@dataclass(frozen=True)
class _Elements:
    md: np.ndarray
    h: np.ndarray
    mid: np.ndarray
    dtvd: np.ndarray        # TVD gained over the element (exact on its arc)
    cos_inc: np.ndarray
    inc: np.ndarray
    a: np.ndarray           # beta^2
    b: np.ndarray           # beta b . g_perp  (per unit weight)
    c: np.ndarray           # |g_perp|^2 = sin^2 I
    w: np.ndarray
    od: np.ndarray
    ei: np.ndarray
    dh: np.ndarray
    mu: np.ndarray
    ks: np.ndarray
    kh: np.ndarray
    bit_tangent: np.ndarray
    layout: StringLayout
    hole: HoleSections


def _elements(trajectory, layout, hole, element_length, friction=None):
    L = layout.L
    n = max(1, math.ceil(L / element_length - 1e-9))
    inner = np.concatenate([layout.depths[1:-1], hole.bottoms, trajectory.md])
    inner = inner[(inner > 0) & (inner < L)]
    md = np.union1d(np.linspace(0.0, L, n + 1), inner)
    # Boundaries a hair from a grid node would make slivers: drop them.
    md = md[np.concatenate([[True], np.diff(md) > 1e-9 * max(1.0, L)])]
    md[-1] = L
    pos, t = trajectory.position_and_tangent_at(md)
    tvd = pos[:, 2]
    t_top, t_bot = t[:-1], t[1:]
    s = t_top + t_bot
    s_len = _norm(s)
    mid_t = s / s_len[:, None]
    d = t_bot - t_top
    chord = _norm(d)
    beta = 2.0 * np.arctan2(chord, s_len)
    # The turn as the arc angle beta along d's direction (|d| = 2 sin(beta/2)).
    turn = d * np.divide(beta, chord, out=np.zeros_like(beta), where=chord > 0)[:, None]
    cos_inc = mid_t[:, 2]
    g_perp = np.array([0.0, 0.0, 1.0]) - cos_inc[:, None] * mid_t
    zmid = 0.5 * (md[:-1] + md[1:])
    ks = np.searchsorted(layout.depths[1:-1], zmid, side="left")
    kh = hole.index_at(zmid)
    mu = hole.frictions[kh] if friction is None else hole.with_friction(friction).frictions[kh]
    od = np.array([sec.OD for sec in layout.sections])[ks]
    dh = hole.diameters[kh]
    radial_clearance(dh, od)
    return _Elements(md=md, h=np.diff(md), mid=zmid, dtvd=np.diff(tvd),
                     cos_inc=cos_inc, inc=np.arccos(np.clip(cos_inc, -1, 1)),
                     a=beta * beta, b=np.einsum("ij,ij->i", turn, g_perp),
                     c=np.einsum("ij,ij->i", g_perp, g_perp),
                     w=layout.buoyed_weight_per_length[ks], od=od, ei=layout.EI[ks], dh=dh,
                     mu=mu, ks=ks, kh=kh, bit_tangent=t[-1], layout=layout, hole=hole)


def _normal(el, wh, T):
    """Wall reaction per element at midpoint tensions ``T`` (see the module docstring)."""
    q = el.a * T * T + 2.0 * el.b * wh * T + el.c * wh * wh
    return np.sqrt(np.maximum(q, 0.0))


def _integrate(el, operation, wob, bit_torque, v_axial, spin, overpull=0.0):
    r = el.od / 2
    speed = np.hypot(v_axial, spin * r)
    u_a, u_t = v_axial / speed, spin * r / speed
    wh = el.w * el.h
    axial_weight = el.w * el.dtvd
    # The BHA body at the bit: a point load along and across the bit's tangent.
    w_bha = el.layout.bha_buoyed_weight
    cos_b = el.bit_tangent[2]
    n_bha = w_bha * math.sqrt(max(0.0, 1.0 - cos_b * cos_b))
    T0 = overpull - wob + w_bha * cos_b - el.mu[-1] * n_bha * u_a[-1]
    M0 = bit_torque + el.mu[-1] * n_bha * r[-1] * u_t[-1]

    def nodes(increments, start):
        out = np.empty(len(increments) + 1)
        out[-1] = start
        out[:-1] = start + np.cumsum(increments[::-1])[::-1]
        return out

    drag = el.mu * u_a
    T = nodes(axial_weight, T0)
    sweeps = 0
    if np.any(drag != 0):
        scale = max(1.0, float(np.sum(np.abs(wh))), abs(T0))
        for sweeps in range(1, _MAX_SWEEPS + 1):
            N = _normal(el, wh, 0.5 * (T[:-1] + T[1:]))
            T_new = nodes(axial_weight - drag * N, T0)
            done = np.max(np.abs(T_new - T)) <= 1e-13 * scale
            T = T_new
            if done:
                break
        else:
            T = _sequential(el, wh, axial_weight, drag, T0)
    N = _normal(el, wh, 0.5 * (T[:-1] + T[1:]))
    if operation == "slide":
        # A string that does not turn carries the motor's reaction torque up unchanged:
        # the wall's torsional friction is static and indeterminate in a soft string.
        M = np.full(len(T), float(bit_torque))
    else:
        M = nodes(el.mu * N * r * u_t, M0)
    return T, M, N, sweeps


def _sequential(el, wh, axial_weight, drag, T0):
    """The same implicit-midpoint equations element by element (each solved by its
    own fixed point, a contraction by ``mu beta / 2``)."""
    T = np.empty(len(el.h) + 1)
    T[-1] = T0
    a, b, c = el.a.tolist(), (el.b * wh).tolist(), (el.c * wh * wh).tolist()
    aw, dr = axial_weight.tolist(), drag.tolist()
    tb = T0
    for k in range(len(el.h) - 1, -1, -1):
        x = aw[k]
        for _ in range(50):
            tm = tb + 0.5 * x
            n = math.sqrt(max(a[k] * tm * tm + 2 * b[k] * tm + c[k], 0.0))
            x_new = aw[k] - dr[k] * n
            if abs(x_new - x) <= 1e-15 * max(1.0, abs(tb)):
                x = x_new
                break
            x = x_new
        tb = tb + x
        T[k] = tb
    return T


def _prepare(trajectory, string, hole, operation, wob, bit_torque, element_length,
             overpull=0.0):
    if not isinstance(trajectory, Trajectory):
        raise ParameterError(f"torque and drag: trajectory={trajectory!r}; expected a "
                             f"Trajectory")
    if trajectory.md[0] != 0:
        raise ParameterError(f"torque and drag: the trajectory '{trajectory.name}' starts at "
                             f"MD {trajectory.md[0]:g} m; expected a survey from the surface "
                             f"(MD 0; add a tie-in station)")
    layout = as_layout(string)
    hole = _hole(hole)
    wob = _value("wob", wob, unit="N")
    bit_torque = _value("bit_torque", bit_torque, unit="N m")
    overpull = _value("overpull", overpull, unit="N")
    element_length = _value("element_length", element_length, strict=True, unit="m")
    L = layout.L
    tol = 1e-9 * max(1.0, L)
    if L > trajectory.md_total + tol:
        raise ParameterError(f"torque and drag: the string is {L:g} m long; expected at most "
                             f"the trajectory's MD {trajectory.md_total:g} m")
    if L > hole.bottom + tol:
        raise ParameterError(f"torque and drag: the string is {L:g} m long; expected at most "
                             f"the hole's MD {hole.bottom:g} m (the bottom of "
                             f"'{hole[-1].name}')")
    if operation in _ON_BOTTOM and L < hole.bottom - 1e-6 * max(1.0, L):
        raise ParameterError(f"torque and drag: operation {operation!r} with a string of "
                             f"{L:g} m in a hole of MD {hole.bottom:g} m; expected the "
                             f"string to reach the bottom (its length equal to the hole's MD)")
    if operation not in _ON_BOTTOM and (wob or bit_torque):
        raise ParameterError(f"torque and drag: wob={wob!r}, bit_torque={bit_torque!r} with "
                             f"operation {operation!r}; expected 0 off bottom")
    if operation in _ON_BOTTOM and overpull:
        raise ParameterError(f"torque and drag: overpull={overpull!r} with operation "
                             f"{operation!r}; expected 0 on bottom (the bit pushes: wob)")
    return layout, hole, wob, bit_torque, element_length, overpull


def torque_and_drag(trajectory: Trajectory, string: StringLayout,
                    hole: HoleSections | list, operation: str, *, wob: float = 0.0,
                    bit_torque: float = 0.0, element_length: float = 1.0,
                    block_speed: float | None = None, rpm: float | None = None,
                    friction: float | ArrayLike | None = None,
                    overpull: float = 0.0) -> TorqueDragResult:
    """Soft-string axial force, torque and side force along the string (module docstring).

    Parameters
    ----------
    trajectory : Trajectory
        The well path, from MD 0.
    string : StringLayout
        Sections top down (a PipeSection or a sequence of them is taken as one); laid
        from MD 0, so the bit is at MD ``string.L``. Its mud gives the buoyancy.
    hole : HoleSections or sequence of HoleSection
        Reaching at least to the bit.
    operation : {"trip_in", "trip_out", "rotate_off_bottom", "rotate_on_bottom", "slide"}
        Tripping in or out (axial friction only, unless ``rpm`` is given with
        ``block_speed``: reaming), rotating off bottom (torque only), rotating on
        bottom (drilling with ``wob`` and ``bit_torque``), sliding (on bottom, moving
        in, not rotating: the ``bit_torque`` carried up unchanged).
    wob : float
        Weight on bit [N], on bottom only.
    bit_torque : float
        Torque at the bit [N m], on bottom only.
    element_length : float
        Target element length [m]; section boundaries and survey stations are nodes too.
    block_speed : float or None
        Axial speed of the string [m/s] (its direction is the operation's); with ``rpm``
        it splits the friction between drag and torque.
    rpm : float or None
        Rotary speed [rev/min].
    friction : float, sequence of float or None
        Overrides the hole sections' friction factors (one for all, or one each).
    overpull : float
        Tension applied at the bit off bottom [N] (a stuck bit, a fish), >= 0.

    Returns
    -------
    TorqueDragResult

    Raises
    ------
    ParameterError
        An unknown operation; a string longer than the trajectory or the hole, or
        shorter than the hole on bottom; WOB or bit torque off bottom; a pipe wider than
        the hole; a speed that contradicts the operation; a value out of range.
    """
    v_axial, spin = _motion(operation, block_speed, rpm)
    layout, hole, wob, bit_torque, element_length, overpull = _prepare(
        trajectory, string, hole, operation, wob, bit_torque, element_length, overpull)
    el = _elements(trajectory, layout, hole, element_length, friction)
    T, M, N, sweeps = _integrate(el, operation, wob, bit_torque, v_axial, spin, overpull)
    return TorqueDragResult(
        operation=operation, md=el.md, axial_force=T, torque=M, md_mid=el.mid,
        normal_force=N, side_force=N / el.h, inclination=el.inc, friction=el.mu,
        weight_per_length=el.w, pipe_od=el.od, bending_stiffness=el.ei, hole_diameter=el.dh,
        string_section=el.ks, hole_section=el.kh, bit_depth=float(el.md[-1]), wob=wob,
        bit_torque=bit_torque, overpull=overpull,
        string_names=tuple(s.name for s in el.layout.sections),
        hole_names=tuple(s.name for s in el.hole), sweeps=sweeps)


def truncate_string(string: StringLayout, length: float) -> StringLayout:
    """The bottom ``length`` metres of a string (the BHA goes in first): the sections
    from the bit up, the top one shortened; the BHA body and the mud kept.

    Parameters
    ----------
    string : StringLayout
        The full string.
    length : float
        [m], ``0 < length <= string.L``.

    Returns
    -------
    StringLayout
    """
    layout = as_layout(string)
    length = _value("length", length, strict=True, unit="m")
    if length > layout.L * (1 + 1e-12):
        raise ParameterError(f"truncate_string: length={length!r} m; expected at most the "
                             f"string's {layout.L:g} m")
    kept, left = [], length
    for sec in reversed(layout.sections):
        if left <= 1e-9:
            break
        take = min(sec.L, left)
        kept.append(sec if take == sec.L else replace(sec, L=take))
        left -= take
    return replace(layout, sections=tuple(reversed(kept)))


@dataclass(frozen=True)
class DragChart:
    """Hook load and surface torque against bit depth for several friction factors.

    Attributes
    ----------
    depths : ndarray (m,)
        Bit depths [m].
    friction_factors : ndarray (k,)
        The friction factors (applied to every hole section).
    operations : tuple of str
        The operations computed.
    hook_load, surface_torque : dict of str -> ndarray (k, m)
        Per operation [N], [N m].
    free_weight : ndarray (m,)
        The string's buoyed weight at each depth [N] (the frictionless vertical line).
    """

    depths: np.ndarray
    friction_factors: np.ndarray
    operations: tuple
    hook_load: dict
    surface_torque: dict
    free_weight: np.ndarray


def drag_chart(trajectory: Trajectory, string: StringLayout, hole: HoleSections | list,
               friction_factors: ArrayLike, depths: ArrayLike | None = None, *,
               operations: tuple = ("trip_in", "trip_out", "rotate_off_bottom"),
               element_length: float = 1.0) -> DragChart:
    """The broomstick chart: hook load (and torque) against bit depth while tripping.

    At each bit depth the string is its bottom part of that length
    (:func:`truncate_string`), laid from MD 0 in the same well.

    Parameters
    ----------
    trajectory : Trajectory
        The well path.
    string : StringLayout
        The full string (its length is the deepest bit depth allowed).
    hole : HoleSections or sequence of HoleSection
        The hole (its friction factors are replaced by each of ``friction_factors``).
    friction_factors : array_like
        One chart line per value.
    depths : array_like or None
        Bit depths [m]; default 40 depths evenly up to the string's length.
    operations : tuple of str
        Off-bottom operations (each of ``"trip_in"``, ``"trip_out"``,
        ``"rotate_off_bottom"``).
    element_length : float
        [m].

    Returns
    -------
    DragChart
    """
    layout = as_layout(string)
    hole = _hole(hole)
    mus = np.atleast_1d(np.asarray(friction_factors, dtype=float))
    if mus.ndim != 1 or not mus.size or not np.all(np.isfinite(mus)) or np.any(mus < 0):
        raise ParameterError(f"drag_chart: friction_factors={friction_factors!r}; expected "
                             f"one or more finite numbers >= 0")
    ops = tuple(operations)
    for op in ops:
        if op not in OPERATIONS or op in _ON_BOTTOM:
            raise ParameterError(f"drag_chart: operation {op!r}; expected one of 'trip_in', "
                                 f"'trip_out', 'rotate_off_bottom'")
    top = min(layout.L, hole.bottom, trajectory.md_total)
    if depths is None:
        depths = np.linspace(top / 40, top, 40)
    depths = np.atleast_1d(np.asarray(depths, dtype=float))
    bad = ~np.isfinite(depths) | (depths <= 0) | (depths > top * (1 + 1e-12))
    if depths.ndim != 1 or bad.any():
        raise ParameterError(f"drag_chart: depths={depths!r}; expected bit depths in "
                             f"(0, {top:g}] m (the string, the hole and the trajectory)")
    hook = {op: np.empty((len(mus), len(depths))) for op in ops}
    torque = {op: np.empty((len(mus), len(depths))) for op in ops}
    free = np.empty(len(depths))
    motion = {op: _motion(op, None, None) for op in ops}
    for j, depth in enumerate(depths):
        part = truncate_string(layout, depth)
        h = _prepare(trajectory, part, hole, ops[0], 0.0, 0.0, element_length)[4]
        free[j] = part.buoyed_weight
        base = _elements(trajectory, part, hole, h)
        for i, mu in enumerate(mus):
            el = replace(base, mu=np.full(len(base.h), float(mu)))
            for op in ops:
                T, M, _, _ = _integrate(el, op, 0.0, 0.0, *motion[op])
                hook[op][i, j], torque[op][i, j] = T[0], M[0]
    return DragChart(depths=depths, friction_factors=mus, operations=ops, hook_load=hook,
                     surface_torque=torque, free_weight=free)
