"""Small demonstration models for the command line, its tests and the docs.

``python -m bondgraph check bondgraph_models.demo:msd`` and friends use them as
``module:function`` factories::

    Se:F ⇀ 1:v ⇀ I:mass          mass-spring-damper, one common velocity v
              ⇀ C:spring
              ⇀ R:damper

:func:`conflict` puts two effort sources on one 0-junction (a causal
conflict); :func:`linked` is a hierarchical model (two instances of one
spring-mass sub-model).
"""

from __future__ import annotations

from bondgraph import GY, C, BondGraph, I, One, R, Se, Zero

__all__ = ["msd", "dc_motor", "conflict", "spring_mass", "linked", "VARIABLES"]

#: What the names of these models mean (:mod:`bondgraph.metadata`): the
#: labels of a parameter study's plots, the units and descriptions of an FMU.
#: The mass-spring-damper is mechanical, the motor electrical and rotary.
VARIABLES = {
    # msd and the spring-mass sub-models
    "e_F": ("force on the mass", "N"), "I_mass": ("mass", "kg"),
    "C_spring": ("spring compliance 1/k", "m/N"), "R_damper": ("damping", "N s/m"),
    "p_mass": ("momentum of the mass", "kg m/s"), "q_spring": ("spring extension", "m"),
    "x": ("spring extension", "m"),
    # dc_motor
    "e_V": ("supply voltage", "V"), "V": ("supply voltage", "V"),
    "R_Ra": ("armature resistance", "Ohm"), "I_La": ("armature inductance", "H"),
    "r_k": ("motor constant", "N m/A"), "I_J": ("rotor inertia", "kg m^2"),
    "R_b": ("bearing friction", "N m s/rad"), "p_La": ("flux linkage", "Wb"),
    "p_J": ("angular momentum of the rotor", "N m s"), "omega": ("rotor speed", "rad/s"),
    "current": ("armature current", "A"),
    "H": ("stored energy", "J"),
    # the factories' build options
    "msd": {"m": ("mass", "kg"), "k": ("spring stiffness", "N/m"), "b": ("damping", "N s/m"),
            "F": ("force on the mass", "N")},
    "dc_motor": {"Ra": ("armature resistance", "Ohm"), "La": ("armature inductance", "H"),
                 "k": ("motor constant", "N m/A"), "J": ("rotor inertia", "kg m^2"),
                 "b": ("bearing friction", "N m s/rad"), "V": ("supply voltage", "V")},
}


def msd(m: float = 1.0, k: float = 4.0, b: float = 0.5, F: float = 1.0) -> BondGraph:
    """Mass-spring-damper driven by a constant force ``F``.

    Parameters
    ----------
    m : float
        Mass [kg].
    k : float
        Spring stiffness [N/m].
    b : float
        Damping [N·s/m].
    F : float
        Force [N].

    States ``p_mass`` (momentum) and ``q_spring`` (extension);
    ``dp/dt = F - k q - b p/m``, ``dq/dt = p/m``.
    """
    bg = BondGraph("msd")
    bg.add(Se("F", F), One("v"), I("mass", m), C("spring", 1.0 / k), R("damper", b))
    bg.connect("F", "v")
    for name in ("mass", "spring", "damper"):
        bg.connect("v", name)
    bg.output("x", bg["spring"].state)
    return bg


def dc_motor(V: float | None = 12.0, Ra: float = 1.0, La: float = 0.5, k: float = 0.05,
             J: float = 0.01, b: float = 0.001) -> BondGraph:
    """DC motor: an electrical and a mechanical 1-junction coupled by a gyrator::

        Se:V ⇀ 1:i ⇀ GY:k ⇀ 1:w ⇀ I:J        (rotor inertia)
                  ⇀ R:Ra        ⇀ R:b        (bearing friction)
                  ⇀ I:La

    States ``p_La`` (flux linkage) and ``p_J`` (angular momentum)::

        dp_La/dt = V − Ra p_La/La − k p_J/J
        dp_J/dt  = k p_La/La − b p_J/J

    ``V=None`` makes the voltage the input ``V``. Outputs ``omega`` [rad/s]
    and ``current`` [A].

    Parameters
    ----------
    V : float or None
        Supply voltage [V]; None: the input ``V``.
    Ra : float
        Armature resistance [Ω].
    La : float
        Armature inductance [H].
    k : float
        Motor constant [N·m/A = V·s/rad].
    J : float
        Rotor inertia [kg·m²].
    b : float
        Bearing friction [N·m·s/rad].
    """
    bg = BondGraph("dc_motor")
    bg.add(Se("V", V), One("i"), R("Ra", Ra), I("La", La), GY("k", k), One("w"),
           I("J", J), R("b", b))
    bg.connect("V", "i")
    bg.connect("i", "Ra")
    bg.connect("i", "La")
    bg.connect("i", "k.p1")
    bg.connect("k.p2", "w")
    bg.connect("w", "J")
    bg.connect("w", "b")
    bg.output("omega", bg["J"].state / bg["J"].parameter)
    bg.output("current", bg["La"].state / bg["La"].parameter)
    return bg


def conflict() -> BondGraph:
    """Two effort sources on one 0-junction: causality cannot be assigned."""
    bg = BondGraph("conflict")
    bg.add(Se("E1", 1.0), Se("E2", 2.0), Zero("node"), R("load", 1.0))
    bg.connect("E1", "node")
    bg.connect("E2", "node")
    bg.connect("node", "load")
    return bg


def spring_mass(m: float = 1.0, k: float = 1.0) -> BondGraph:
    """A sub-model: a mass on a 1-junction, a spring behind it; exposes ``drive``
    (the mass's velocity junction) and ``tip`` (the spring's far end).

    Parameters
    ----------
    m : float
        Mass [kg].
    k : float
        Spring stiffness [N/m].
    """
    sub = BondGraph("spring_mass")
    sub.add(One("v"), I("mass", m), Zero("f"), C("spring", 1.0 / k))
    sub.connect("v", "mass")
    sub.connect("v", "f")
    sub.connect("f", "spring")
    sub.expose("drive", "v")
    sub.expose("tip", "f")
    return sub


def linked() -> BondGraph:
    """Two spring-mass sub-models in series, driven by a force, damped at the tip."""
    bg = BondGraph("linked")
    bg.add(Se("F", 1.0), R("damper", 0.2))
    bg.add(spring_mass(1.0, 4.0), name="first")
    bg.add(spring_mass(0.5, 2.0), name="second")
    bg.connect("F", "first.drive")
    bg.connect("first.tip", "second.drive")
    bg.connect("second.tip", "damper")
    return bg
