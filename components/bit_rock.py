"""Bit–rock interaction at the bit of a drill string (note D1 of docs/physics.md).

Two laws, each added to a :class:`~bondgraph_components.drillstring.DrillString` at its
bit (``z = L``), acting on the bit's spin ``omega_b = theta_dot + psi_dot(L)``
and on its axial position ``U`` (the centre line's ``a_z(L)``, with the
foreshortening when the string has it), so that a user assembles a drilling
model the way Case 1 is assembled.

Velocity-weakening friction (Navarro-López & Cortés 2007, JSV 307; the stick
phase after Karnopp 1985)::

    T_b = W r mu(omega_b) sign(omega_b),
    mu(omega) = mu_c + (mu_s - mu_c) exp(-gamma |omega| / v_f),

with the weight on bit ``W`` (the parameter ``W_ob``, shared with the hook
load of the drilling model) and, inside the speed band ``|omega_b| <= D_v``,
a true stick: the bit torque holds the bit still (the Karnopp stick-slip
element, :class:`bondgraph.StickSlip`) as long as that takes no more than
``W r mu_s``. ``stick="smooth"`` replaces the stick by ``tanh(omega/D_v)``.
The axial reaction comes from the rock below the bit, :func:`add_rock_contact`.

Cutting and frictional contact of a drag bit (Richard, Germay & Detournay
2007, JSV 305; Germay et al. 2009, JSV 325), with ``n`` blades of a bit of
radius ``a``::

    d   = n [U(t) - S(t)],       S = max over k >= 1 of U(t_k),
          Phi(t) - Phi(t_k) = 2 pi k / n                             (depth of cut)
    W_c = a zeta eps d+,  T_c = a^2 eps d+ / 2                       (cutting)
    W_f = a sigma l c(d), T_f = a mu gamma W_f / 2                   (contact)

``Phi = theta + psi(L)`` the bit's angle, ``S`` the rock surface under the
blade: the deepest earlier pass at that angle (a blade cuts only where it is
below it; after a bounce the surface is the one left before the bounce, not
the lifted path of the previous blade), ``d+ = max(d, 0)`` (no cutting while
the bit is above the surface: bit bounce) and ``c(d) = min(1, d+ / d_eps)``
a contact indicator that mobilises the wear flats over the first ``d_eps``
of depth (a regularisation of their switch at ``d = 0``; default 0.1 mm).
While the bit cuts, ``S`` is its own axial position one blade passage
earlier, the state-dependent delay of Richard et al. The surface is a
running-maximum :class:`bondgraph.Delayed` value of ``U`` along ``Phi``: the
history records ``max(U, S)``, the surface each pass leaves (see
:mod:`bondgraph.delay` for how it is integrated). The torque is a stick-slip element again, sliding at
``T_c [omega > 0] + T_f sign(omega)`` (no cutting while turning backwards)
and sticking up to ``T_c + T_f``; the axial force ``W_c + W_f`` acts upwards
on the bit.

Sign convention: ``z`` and ``U`` point down; the forces of the rock on the
string are upward (negative ``z``) and the torques oppose the spin.
"""

import math

import sympy

from bondgraph import MSe, R, C, StickSlip, Delayed
from bondgraph.exceptions import ParameterError

from .bit_laws import BIT_LAWS, RGD, VELOCITY_WEAKENING, rgd_equilibrium_depth
from bondgraph.checks import is_finite_number, is_integer

__all__ = ["add_velocity_weakening_bit", "add_rgd_bit", "add_rock_contact",
           "VELOCITY_WEAKENING", "RGD", "rgd_equilibrium_depth", "BIT_LAWS"]

def _check(law, name, value, positive=True):
    if not is_finite_number(value) or value < 0 or (positive and value == 0):
        want = "a number > 0" if positive else "a number >= 0"
        raise ParameterError(f"{law} bit: {name}={value!r}; expected {want}")
    return float(value)


def _bit_ports(string):
    """The bit's spin and axial junctions (made once)."""
    if "bit_jspin" not in string.elements:
        string.add_node("bit", string.layout.L, axes=("z",), spin=True)
    return "bit_jspin", "bit_jz"


def _parameters(element, values):
    """Named parameters, with defaults carried by ``element``."""
    syms = {}
    for name, value in values.items():
        sym = sympy.Symbol(name)
        element.defaults[sym] = float(value)
        syms[name] = sym
    return syms


def add_velocity_weakening_bit(string, wob=None, radius=None, mu_static=None,
                               mu_coulomb=None, gamma=None, v_f=None, band=None,
                               stick="karnopp", wob_symbol="W_ob", normal_force=None):
    """Velocity-weakening bit friction on the string's bit (module docstring).

    Parameters (defaults :data:`VELOCITY_WEAKENING`): ``wob`` [N], ``radius`` [m],
    ``mu_static``, ``mu_coulomb`` (-), ``gamma`` (-), ``v_f`` [rad/s], ``band``
    ``D_v`` [rad/s]; ``stick`` ``"karnopp"`` (true stick) or ``"smooth"``
    (``tanh(omega/D_v)``). They become the named parameters ``W_ob``,
    ``r_bit``, ``mu_s_bit``, ``mu_c_bit``, ``gamma_bit``, ``vf_bit`` (and the
    band ``D_bit``), which a parameter study changes without a rebuild.

    ``normal_force`` (a SymPy expression of the states, >= 0) replaces the
    weight on bit ``W`` of the law: the rock's reaction of
    :func:`add_rock_contact` (its ``"normal_force"``), so that the torque
    follows the weight the bit carries and vanishes off bottom. There is no
    parameter ``W_ob`` then (``wob`` is unused).

    Returns
    -------
    dict
        The parameter symbols by name.
    """
    d = dict(VELOCITY_WEAKENING)
    given = dict(wob=wob, radius=radius, mu_static=mu_static, mu_coulomb=mu_coulomb,
                 gamma=gamma, v_f=v_f, band=band)
    d.update({k: v for k, v in given.items() if v is not None})
    for k in ("radius", "v_f", "band"):
        _check("velocity-weakening", k, d[k])
    for k in ("wob", "mu_static", "mu_coulomb", "gamma"):
        _check("velocity-weakening", k, d[k], positive=False)
    if d["mu_coulomb"] > d["mu_static"]:
        raise ParameterError(f"velocity-weakening bit: mu_coulomb={d['mu_coulomb']!r} > "
                             f"mu_static={d['mu_static']!r}; expected mu_c <= mu_s")
    if stick not in ("karnopp", "smooth"):
        raise ParameterError(f"velocity-weakening bit: stick={stick!r}; expected 'karnopp' "
                             f"or 'smooth'")
    spin, _ = _bit_ports(string)
    W, r, mus, muc, gam, vf = (sympy.Symbol(n) for n in
                               (wob_symbol, "r_bit", "mu_s_bit", "mu_c_bit", "gamma_bit",
                                "vf_bit"))
    if normal_force is not None:
        W = sympy.sympify(normal_force)

    def mu(w):
        return muc + (mus - muc) * sympy.exp(-gam * sympy.Abs(w) / vf)
    if stick == "karnopp":
        el = StickSlip("bit_friction", slip=lambda w: W * r * mu(w) * sympy.sign(w),
                       static=W * r * mus, band=d["band"])
    else:
        Dv = sympy.Symbol("D_bit")
        el = R("bit_friction", law=lambda w: W * r * mu(w) * sympy.tanh(w / Dv))
        el.defaults[Dv] = d["band"]
    values = {wob_symbol: d["wob"]} if normal_force is None else {}
    params = _parameters(el, {**values, "r_bit": d["radius"],
                              "mu_s_bit": d["mu_static"], "mu_c_bit": d["mu_coulomb"],
                              "gamma_bit": d["gamma"], "vf_bit": d["v_f"]})
    string.add(el)
    string.connect(spin, "bit_friction")
    return params


def add_rock_contact(string, stiffness=1e8, damping=1e6, preload=0.0, unilateral=False):
    """The rock below the bit as a spring and damper on its axial position
    that act only in contact (for bit laws without their own axial reaction).

    The spring's state is the penetration ``delta`` (its own state, integrating
    the bit's axial velocity from ``preload`` [m]; ``delta < 0`` is the bit's
    height above the hole bottom); the reaction ``k max(delta, 0)`` and the
    damping ``c delta_dot`` (while in contact) push the bit up. Named ``rock``
    (stiffness parameter ``rock_k`` [N/m], damping ``rock_c`` [N s/m]).

    With ``unilateral=True`` the contact never pulls: the damper's force is
    held to ``c delta_dot >= -k delta`` (the total ``max(k delta + c
    delta_dot, 0)`` while ``delta > 0``), so that a bit leaving the rock faster
    than the spring relaxes separates instead of being held down by the
    damper. The damper stays passive (its power ``e f >= 0`` on both sides of
    the limit). Without it (the default, as before), the damper alone may
    pull the bit down during such a lift-off.

    Returns
    -------
    dict
        The parameter symbols ``rock_k``, ``rock_c``; ``"delta"`` the
        penetration's state symbol and ``"normal_force"`` the spring's force
        ``k max(delta, 0)``.
    """
    k = _check("rock contact", "stiffness", stiffness)
    c = _check("rock contact", "damping", damping, positive=False)
    _, axial = _bit_ports(string)
    ks, cs = sympy.Symbol("rock_k"), sympy.Symbol("rock_c")
    spring = C("rock", energy=lambda q: ks * sympy.Max(q, 0) ** 2 / 2)
    spring.defaults[ks] = k
    delta = spring.state
    if unilateral:
        def law(f):
            return sympy.Max(cs * f, -ks * sympy.Max(delta, 0)) * sympy.Heaviside(delta)
    else:
        def law(f):
            return cs * f * sympy.Heaviside(delta)
    damper = R("rock_damping", law=law)
    damper.defaults[cs] = c
    string.add(spring, damper)
    string.connect(axial, "rock")
    string.connect(axial, "rock_damping")
    string.rock_preload = float(preload)
    return {"rock_k": ks, "rock_c": cs, "delta": delta,
            "normal_force": ks * sympy.Max(delta, 0)}


def add_rgd_bit(string, wob=97347.0, radius=None, blades=None, epsilon=None, zeta=None,
                sigma=None, wear_flat=None, mu=None, gamma=None, contact_depth=None,
                band=None, surface=None):
    """The Richard-Germay-Detournay cutting and contact law on the string's bit
    (module docstring), with the depth of cut below the rock surface the
    earlier blade passes left.

    Parameters (defaults :data:`RGD`): ``radius`` ``a`` [m], ``blades`` ``n``,
    ``epsilon`` [Pa], ``zeta`` (-), ``sigma`` [Pa], ``wear_flat`` ``l`` [m]
    (total over the blades), ``mu``, ``gamma`` (-), ``contact_depth``
    ``d_eps`` [m], ``band`` [rad/s]. ``wob`` [N] sets the history before the
    start: the depth of cut that carries it at rest (:func:`rgd_equilibrium_depth`),
    so that the drilling equilibrium is also the start of the cutting law.
    Parameters ``eps_bit``, ``zeta_bit``, ``sigma_bit``, ``l_bit``, ``mu_bit``,
    ``gamma_bit``, ``a_bit`` change without a rebuild; the blade count does
    not (it sets the delay).

    ``surface`` (a parameter name) makes the rock surface before the start a
    parameter of that name: the surface lies that far below the bit's axial
    position at t = 0 [m] (default value ``-d0/n``, the bit on bottom at
    ``wob``; a clearance ``c > 0`` starts the bit ``c`` above a flat bottom,
    off bottom). Without it the surface is the number ``-d0/n``, as before.
    """
    d = dict(RGD)
    given = dict(radius=radius, blades=blades, epsilon=epsilon, zeta=zeta, sigma=sigma,
                 wear_flat=wear_flat, mu=mu, gamma=gamma, contact_depth=contact_depth, band=band)
    d.update({k: v for k, v in given.items() if v is not None})
    for k in ("radius", "epsilon", "zeta", "band"):
        _check("RGD", k, d[k])
    for k in ("sigma", "wear_flat", "mu", "gamma", "contact_depth"):
        _check("RGD", k, d[k], positive=False)
    n = d["blades"]
    if not is_integer(n) or n < 1:
        raise ParameterError(f"RGD bit: blades={n!r}; expected an integer >= 1")
    spin, axial = _bit_ports(string)
    L = string.layout.L
    U = string.position(L)[2]
    Phi = string.state("theta") + string.twist(L)
    a, eps, zeta, sig, lf, mub, gam = (sympy.Symbol(s) for s in (
        "a_bit", "eps_bit", "zeta_bit", "sigma_bit", "l_bit", "mu_bit", "gamma_bit"))
    d0 = rgd_equilibrium_depth(wob, d["radius"], d["epsilon"], d["zeta"], d["sigma"],
                               d["wear_flat"], d["contact_depth"])
    d_eps = sympy.Float(d["contact_depth"]) if d["contact_depth"] else None
    # The rock surface: the deepest earlier pass at this angle, not the previous
    # blade's path, which a bounce lifted off the rock.
    initial = sympy.Float(-d0 / n) if surface is None else sympy.Symbol(surface)
    rock = Delayed(U, sympy.Float(2 * math.pi / n), along=Phi, initial=initial,
                   running_max=True)
    depth = n * (U - rock)
    cut = sympy.Max(depth, 0)
    contact = sympy.Min(1, cut / d_eps) if d_eps is not None else sympy.Heaviside(depth)
    W_c, T_c = a * zeta * eps * cut, a**2 * eps * cut / 2
    W_f = a * sig * lf * contact
    T_f = a * mub * gam * W_f / 2
    torque = StickSlip("bit_friction",
                       slip=lambda w: T_c * (1 + sympy.sign(w)) / 2 + T_f * sympy.sign(w),
                       static=T_c + T_f, band=d["band"])
    force = MSe("bit_force", -(W_c + W_f))
    values = {} if surface is None else {surface: -d0 / n}
    params = _parameters(torque, {"a_bit": d["radius"], "eps_bit": d["epsilon"],
                                  "zeta_bit": d["zeta"], "sigma_bit": d["sigma"],
                                  "l_bit": d["wear_flat"], "mu_bit": d["mu"],
                                  "gamma_bit": d["gamma"], **values})
    string.add(torque, force)
    string.connect(spin, "bit_friction")
    string.connect("bit_force", axial)
    string.rgd_depth = d0
    return params
