"""A well described in one YAML file: trajectory, hole sections, the string
from the bit up, mud, bit law, operating point and an optional schedule.

The format is documented in ``docs/wellfile.md`` (an annotated example there,
and ``examples/wells/``). In short::

    name: ...
    trajectory: {profile: build_and_hold, md: 4000 m, kick_off: ..., ...}
                | {survey: file.csv, length_unit: ft} | {stations: [[md, inc, azi], ...]}
    hole: [{name, bottom, diameter, friction, cased}, ...]     # top to bottom
    bit: {diameter, mass, inertia, imbalance}
    string: [{type, name, od, id, length | joints + joint_length, weight, gauge}, ...]
                                                               # from the bit up
    mud: {density, torsional_damping, lateral_damping}
    bit_law: {law, mu_static, mu_coulomb, gamma, rock_stiffness, rock_damping, band}
    operating: {rpm, wob, controller, top_drive_inertia, K_factor, t_end}
    schedule: [{t, rpm, wob, hook_load, rop}, ...]              # or columns
    steel: {density, E, G}
    drilling: {any other option of the drilling case, in SI}

Values are plain numbers in the field's unit (SI; rpm, degrees and degrees
per 30 m for speeds, angles and build rates) or strings with a unit
(:mod:`.units`). Whatever cannot be read is refused with a
:class:`WellFileError` naming the field, its line and what was expected.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

from typing import TYPE_CHECKING

from ._operating import (BIT_LAW, bit_law, mud, operating, schedule,
                         torque_drag)
from ._reader import Reader, WellFileError, dotted, load_yaml

if TYPE_CHECKING:
    from bondgraph_components.drillstring.layout import StringLayout

    from .trajectory import Trajectory

__all__ = ["Well", "WellFileError", "read_well", "STRING_TYPES", "MD_TOLERANCE"]

#: The string's component types and their default section names (those of
#: the drilling case's presets).
STRING_TYPES = {"drill_pipe": "drill pipe", "heavy_weight": "heavy-weight pipe",
                "collar": "drill collars", "stabiliser": "stabiliser",
                "component": "BHA component"}

#: How far [m] the string's length may be from the hole's measured depth: the
#: bit is on bottom. Half a metre: below a tool joint's length, above the
#: rounding of a tally written in feet.
MD_TOLERANCE = 0.5

#: Steel of the sections unless the file says otherwise (PipeSection's).
STEEL = dict(density=7850.0, E=200e9, G=79.3e9)

#: Weight per length against the steel body's own (rho_s A): lighter than
#: the body is a wrong unit or a wrong ID; more than 2.5 times is more than
#: any tool joint or upset adds.
WEIGHT_RATIO = (0.9, 2.5)

_TOP = ("name", "description", "trajectory", "hole", "bit", "string", "mud", "bit_law",
        "operating", "schedule", "steel", "drilling", "torque_drag")
_ITEM = ("type", "name", "od", "id", "length", "joints", "joint_length", "weight",
         "density", "E", "G", "gauge")
#: Drilling options the well's own sections set (not in ``drilling:``).
_SET_BY_WELL = {
    "sections": "string", "hole_diameter": "hole[-1].diameter", "bit_diameter": "bit.diameter",
    "mud_density": "mud.density", "torsional_fluid_damping": "mud.torsional_damping",
    "lateral_fluid_damping": "mud.lateral_damping", "contact_friction": "hole[-1].friction",
    "stabilisers": "string (type: stabiliser)",
    "stabiliser_clearance": "string (the stabilisers' gauge)", "bha_mass": "bit.mass",
    "bha_inertia": "bit.inertia", "imbalance": "bit.imbalance", "bit": "bit_law.law",
    "rpm": "operating.rpm", "omega": "operating.rpm", "wob": "operating.wob",
    "controller": "operating.controller", "I_td": "operating.top_drive_inertia",
    "K_factor": "operating.K_factor", "t_end": "operating.t_end", "schedule": "schedule",
    **{k: f"bit_law.{k}" for k in BIT_LAW if k != "law"}}


def read_well(path: str | os.PathLike) -> Well:
    """The well of the YAML file ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        The well file; a survey file it names is read relative to its folder.

    Returns
    -------
    Well

    Raises
    ------
    WellFileError
        A malformed file: the message names the field (``string[2].od``), its
        line, the value and what was expected.
    """
    path = os.fspath(path)
    data, lines = load_yaml(path)
    return Well._parse(data, Reader(path, lines, os.path.dirname(os.path.abspath(path))))


@dataclass(frozen=True)
class Well:
    """A well read from a file or a dict (:meth:`from_dict`), SI inside.

    Attributes
    ----------
    name : str
    source : str or None
        The file it was read from.
    trajectory_spec : dict
        ``kind`` (``"profile"``, ``"stations"`` or ``"survey"``) and its data
        (profile name and parameters; stations ``(md, inc, azi)`` in m and
        degrees; the survey file and its length unit).
    md : float
        Measured depth of the hole [m] (the trajectory's last).
    hole : tuple of dict
        Hole sections top to bottom: name, bottom [m MD], diameter [m],
        friction, cased; the last one's bottom is :attr:`md`.
    bit : dict
        diameter [m], mass [kg], inertia [kg m^2], imbalance [m].
    items : tuple of dict
        The string's components from the bit up, each with its type, name,
        length, OD, ID [m], steel (rho [kg/m^3], E, G [Pa]) and ``bottom``,
        its height above the bit [m].
    sections : tuple of dict
        The layout's sections, top to bottom (adjacent equal components
        merged): name, length, OD, ID, rho, E, G. The top one takes up the
        difference between the tally and the MD, so their lengths add up to
        :attr:`md`: the bit is on bottom.
    tally : float
        The string's length as the file gives it [m] (within
        :data:`MD_TOLERANCE` of :attr:`md`).
    stabilisers : tuple of float
        Heights of the stabilisers' centres above the bit [m].
    stabiliser_gauge : float or None
        Their blade diameter [m].
    mud : dict
        density [kg/m^3], and the fluid damping per length when given.
    bit_law : dict
        ``law`` and the law's coefficients given.
    operating : dict
        The operating point as drilling options (``rpm``, ``wob``, ...).
    schedule : dict or None
        The operating sequence: ``t`` [s] and any of ``rpm``, ``wob`` [N],
        ``hook_load`` [N], ``rop`` [m/s], one value per time; ``off_bottom``
        [m] when ``operating.off_bottom`` gives it.
    drilling : dict
        Other drilling options, as given under ``drilling:``.
    torque_drag : dict
        Settings of the torque-and-drag command: ``bit_torque`` [N m],
        ``friction_factors``, ``element_length`` [m], those given.
    origin : dict
        Drilling option -> ``(field, line)`` of the file that set it.
    """

    name: str
    source: str | None
    trajectory_spec: dict
    md: float
    hole: tuple
    bit: dict
    items: tuple
    sections: tuple
    tally: float
    stabilisers: tuple
    stabiliser_gauge: float | None
    mud: dict
    bit_law: dict
    operating: dict
    schedule: dict | None
    drilling: dict
    torque_drag: dict = field(default_factory=dict)
    origin: dict = field(repr=False, compare=False, default_factory=dict)

    @classmethod
    def from_dict(cls, data: dict, source: str | None = None,
                  base_dir: str | None = None) -> Well:
        """The well described by ``data`` (what the YAML file holds).

        Parameters
        ----------
        data : dict
            The well's fields.
        source : str, optional
            Named in the messages (no line numbers without the file).
        base_dir : str, optional
            Folder of a survey file's relative name (default: ``source``'s
            folder, else the working directory).
        """
        if base_dir is None:
            base_dir = os.path.dirname(os.path.abspath(source)) if source else os.getcwd()
        return cls._parse(data, Reader(source, None, base_dir))

    # -- parsing -------------------------------------------------------------------
    @classmethod
    def _parse(cls, data, r: Reader) -> Well:
        r.mapping(data, (), _TOP, required=("trajectory", "hole", "bit", "string", "mud"))
        origin = {}
        name = r.text(data, (), "name", default=os.path.splitext(
            os.path.basename(r.source))[0] if r.source else "well")
        steel = _steel(data.get("steel", {}), r)
        spec, md = _trajectory(data["trajectory"], r)
        hole = _hole(data["hole"], r, md)
        bottom_hole = hole[-1]
        bit = _bit(data["bit"], r, bottom_hole)
        items = _string(data["string"], r, steel, hole, bit)
        length = items[-1]["bottom"] + items[-1]["length"]
        if abs(length - md) > MD_TOLERANCE:
            raise r.error(("string",), f"the string is {length:.2f} m long and the hole's "
                                       f"measured depth is {md:.2f} m ({length - md:+.2f} m); "
                                       f"expected the bit on bottom: the string's length "
                                       f"within {MD_TOLERANCE} m of the trajectory's MD")
        stab = [it for it in items if it["type"] == "stabiliser"]
        gauges = {it["gauge"] for it in stab}
        if len(gauges) > 1:
            k = next(i for i, it in enumerate(items) if it["type"] == "stabiliser"
                     and it["gauge"] != stab[0]["gauge"])
            raise r.error(("string", items[k]["index"], "gauge"),
                          f"{items[k]['gauge'] / 0.0254:g} in, another gauge than the first "
                          f"stabiliser's {stab[0]['gauge'] / 0.0254:g} in; expected one gauge "
                          f"for all (the drilling model takes one stabiliser clearance)")
        mud_ = mud(data["mud"], r)
        law = bit_law(data.get("bit_law", {}), r)
        point = operating(data.get("operating", {}), r)
        sequence, cells = schedule(data["schedule"], r) \
            if data.get("schedule") is not None else (None, {})
        if "off_bottom" in point:
            if sequence is None:
                raise r.error(("operating", "off_bottom"), "an off-bottom start without a "
                                                          "schedule; expected a schedule: "
                                                          "section with it")
            sequence["off_bottom"] = point.pop("off_bottom")
        drilling = r.mapping(data.get("drilling", {}), ("drilling",),
                             tuple(data.get("drilling", {}) or ()))
        for key in drilling:
            if key in _SET_BY_WELL:
                raise r.error(("drilling", key), f"{key!r} is set by the well's "
                                                 f"{_SET_BY_WELL[key]}; expected it there")
        _origins(origin, r, len(hole), drilling)
        origin.update({cell: (dotted(path), r.line(path)) for cell, path in cells.items()})
        return cls(name=name, source=r.source, trajectory_spec=spec, md=md, hole=hole,
                   bit=bit, items=tuple(items), sections=_merge(items, md - length),
                   tally=length, stabilisers=tuple(
                       it["bottom"] + it["length"] / 2 for it in stab),
                   stabiliser_gauge=stab[0]["gauge"] if stab else None, mud=mud_,
                   bit_law=law, operating=point, schedule=sequence,
                   drilling=dict(drilling), torque_drag=torque_drag(
                       data.get("torque_drag", {}), r), origin=origin)

    # -- what the library takes -----------------------------------------------------
    def options(self) -> dict:
        """The drilling case's options for this well
        (:data:`bondgraph_models.drilling.DEFAULTS`): the sections (top to
        bottom, each with its steel), the bottom hole's diameter and friction
        factor, the bit, the stabilisers and their clearance, the mud, the bit
        law, the operating point, the schedule and the ``drilling:`` extras.

        Returns
        -------
        dict
        """
        hole = self.hole[-1]
        o = dict(sections=tuple(dict(s) for s in self.sections),
                 hole_diameter=hole["diameter"], bit_diameter=self.bit["diameter"],
                 contact_friction=hole["friction"], mud_density=self.mud["density"],
                 stabilisers=self.stabilisers, bha_mass=self.bit["mass"],
                 bha_inertia=self.bit["inertia"], imbalance=self.bit["imbalance"])
        if self.stabiliser_gauge is not None:
            o["stabiliser_clearance"] = (hole["diameter"] - self.stabiliser_gauge) / 2
        for key, option in (("torsional_damping", "torsional_fluid_damping"),
                            ("lateral_damping", "lateral_fluid_damping")):
            if key in self.mud:
                o[option] = self.mud[key]
        law = dict(self.bit_law)
        o["bit"] = law.pop("law")
        o.update(law)
        o.update(self.operating)
        if self.schedule is not None:
            o["schedule"] = {k: list(v) if isinstance(v, list) else v
                             for k, v in self.schedule.items()}
        o.update(self.drilling)
        return o

    def layout(self) -> StringLayout:
        """The string's :class:`~bondgraph_components.drillstring.layout.StringLayout`
        (sections top to bottom, the bit's body, the mud in the bottom hole).

        Returns
        -------
        StringLayout
        """
        from bondgraph_components.drillstring.layout import Mud, StringLayout
        from bondgraph_components.drillstring.section import PipeSection
        o = self.options()
        sections = tuple(PipeSection(L=s["length"], OD=s["OD"], ID=s["ID"], rho=s["rho"],
                                     E=s["E"], G=s["G"], cross_section="tube",
                                     name=s["name"]) for s in self.sections)
        mud = Mud(density=o["mud_density"], hole_diameter=o["hole_diameter"],
                  torsional_damping=o.get("torsional_fluid_damping", 0.0),
                  lateral_damping=o.get("lateral_fluid_damping", 0.0))
        m, e = self.bit["mass"], self.bit["imbalance"]
        return StringLayout(sections, bha_mass=m, bha_inertia=max(self.bit["inertia"],
                                                                  m * e * e),
                            bha_eccentricity=e, mud=mud)

    def trajectory(self) -> Trajectory:
        """The well path (:class:`bondgraph_components.wells.trajectory.Trajectory`).

        Returns
        -------
        Trajectory
        """
        return _build_trajectory(self.trajectory_spec)

    def hole_sections(self) -> list:
        """The hole sections (:class:`bondgraph_components.wells.hole.HoleSection`),
        top to bottom.

        Returns
        -------
        list of HoleSection
        """
        from .hole import HoleSection
        return [HoleSection(h["name"], h["bottom"], h["diameter"], h["friction"],
                            cased=h["cased"]) for h in self.hole]

    @property
    def string_length(self) -> float:
        """The string's length [m]."""
        return float(sum(s["length"] for s in self.sections))

    def describe(self) -> dict:
        """The well as a summary holds it (SI, JSON-able).

        Returns
        -------
        dict
        """
        spec = {k: (list(map(list, v)) if k == "stations" else v)
                for k, v in self.trajectory_spec.items()}
        return dict(name=self.name, file=self.source, md=self.md, trajectory=spec,
                    hole=[dict(h) for h in self.hole], bit=dict(self.bit),
                    string=[{k: v for k, v in it.items() if k != "index"}
                            for it in self.items],
                    stabilisers=list(self.stabilisers), string_length=self.string_length,
                    tally=self.tally,
                    schedule=self.schedule)

    def where(self, option: str) -> tuple | None:
        """``(field, line)`` of the file that set the drilling option
        ``option``, or None.

        Parameters
        ----------
        option : str
            A drilling option's name.
        """
        return self.origin.get(option)


# -- the sections of the file ---------------------------------------------------------
def _steel(data, r):
    r.mapping(data, ("steel",), ("density", "E", "G"))
    return dict(density=r.quantity(data, ("steel",), "density", "density",
                                   STEEL["density"], ">0"),
                E=r.quantity(data, ("steel",), "E", "modulus", STEEL["E"], ">0"),
                G=r.quantity(data, ("steel",), "G", "modulus", STEEL["G"], ">0"))


def _trajectory(data, r):
    from ._trajectory_spec import read_trajectory
    return read_trajectory(data, r)


def _build_trajectory(spec):
    from ._trajectory_spec import build_trajectory
    return build_trajectory(spec)


def _hole(data, r, md):
    p = ("hole",)
    r.sequence(data, p, "a list of hole sections, top to bottom (name, bottom, diameter, "
                        "friction, cased)")
    out, last = [], 0.0
    for i, h in enumerate(data):
        q = p + (i,)
        r.mapping(h, q, ("name", "bottom", "diameter", "friction", "cased"),
                  required=("bottom", "diameter", "friction"))
        bottom = r.quantity(h, q, "bottom", "length", sign=">0")
        if bottom <= last:
            raise r.error(q + ("bottom",), f"{h['bottom']!r} ({bottom:.2f} m) is not below "
                                           f"the section above ({last:.2f} m); expected the "
                                           f"sections top to bottom, by their bottom MD")
        cased = r.flag(h, q, "cased", False)
        out.append(dict(name=r.text(h, q, "name", default="casing" if cased else "open hole"),
                        bottom=bottom,
                        diameter=r.quantity(h, q, "diameter", "length", sign=">0"),
                        friction=r.number(h, q, "friction", sign=">=0"), cased=cased))
        last = bottom
    if abs(last - md) > MD_TOLERANCE:
        raise r.error(p + (len(data) - 1, "bottom"),
                      f"the last hole section ends at {last:.2f} m and the trajectory's MD "
                      f"is {md:.2f} m; expected the hole sections to end at the trajectory's "
                      f"MD (within {MD_TOLERANCE} m)")
    # The hole's bottom is the trajectory's: what the tolerance allowed is rounding.
    out[-1]["bottom"] = md
    return tuple(out)


def _bit(data, r, bottom_hole):
    p = ("bit",)
    r.mapping(data, p, ("diameter", "mass", "inertia", "imbalance"),
              required=("diameter", "mass"))
    d = r.quantity(data, p, "diameter", "length", sign=">0")
    if d > bottom_hole["diameter"] * (1 + 1e-12):
        raise r.error(p + ("diameter",), f"{data['diameter']!r} is larger than the bottom "
                                         f"hole's diameter {bottom_hole['diameter']:.5f} m; "
                                         f"expected a bit no larger than the hole it drills")
    mass = r.quantity(data, p, "mass", "mass", sign=">=0")
    # Without a polar moment: a solid disc of the bit's diameter.
    inertia = r.quantity(data, p, "inertia", "inertia", mass * d * d / 8, sign=">=0")
    return dict(diameter=d, mass=mass, inertia=inertia,
                imbalance=r.quantity(data, p, "imbalance", "length", 0.0, sign=">=0"))


def _string(data, r, steel, hole, bit):
    p = ("string",)
    r.sequence(data, p, "a list of the string's components from the bit up")
    items, height = [], 0.0
    for i, it in enumerate(data):
        q = p + (i,)
        r.mapping(it, q, _ITEM, required=("type",))
        kind = r.text(it, q, "type", choices=tuple(STRING_TYPES))
        item = dict(index=i, type=kind, name=r.text(it, q, "name", STRING_TYPES[kind]),
                    bottom=height)
        if kind == "stabiliser":
            item["gauge"] = r.quantity(it, q, "gauge", "length", sign=">0")
            length = r.quantity(it, q, "length", "length", 0.0, sign=">=0")
        else:
            for key in ("gauge",):
                if key in it:
                    raise r.error(q + (key,), f"a gauge on a {kind}; expected it on a "
                                              f"component of type stabiliser")
            length = _length(it, q, r)
        item["length"] = length
        if length > 0:
            _body(it, q, r, item, steel)
        else:
            for key in ("od", "id", "weight", "density", "E", "G"):
                if key in it:
                    raise r.error(q + (key,), f"a stabiliser without a length has no "
                                              f"body; expected {key} only with a length")
        _fits(item, q, r, hole, bit)
        height += length
        items.append(item)
    if items[0]["type"] == "stabiliser" and items[0]["length"] == 0:
        raise r.error(p + (0,), "a stabiliser at the bit; the bit's gauge is the near-bit "
                                "support: expected the first component a body above the bit")
    if not any(it["length"] > 0 for it in items):
        raise r.error(p, "no component with a length; expected the string's components")
    return items


def _length(it, q, r):
    if ("length" in it) == ("joints" in it):
        raise r.error(q, "expected either length or joints (with joint_length)"
                         + (", not both" if "length" in it else ""))
    if "length" in it:
        if "joint_length" in it:
            raise r.error(q + ("joint_length",), "joint_length with length; expected "
                                                 "joint_length only with joints")
        return r.quantity(it, q, "length", "length", sign=">0")
    if "joint_length" not in it:
        raise r.error(q, "joints without joint_length; expected e.g. joint_length: 31 ft")
    return r.count(it, q, "joints") * r.quantity(it, q, "joint_length", "length", sign=">0")


def _body(it, q, r, item, steel):
    od = r.quantity(it, q, "od", "length", sign=">0")
    idd = r.quantity(it, q, "id", "length", sign=">=0")
    if idd >= od:
        raise r.error(q + ("id",), f"{it['id']!r} is not smaller than the OD "
                                   f"{it['od']!r}; expected ID < OD")
    rho = r.quantity(it, q, "density", "density", steel["density"], ">0")
    area = math.pi * (od * od - idd * idd) / 4
    if "weight" in it:
        w = r.quantity(it, q, "weight", "linear_weight", sign=">0")
        lo, hi = WEIGHT_RATIO
        body = rho * area
        if not lo <= w / body <= hi:
            lbft = 0.45359237 / 0.3048
            raise r.error(q + ("weight",),
                          f"{it['weight']!r} ({w:.2f} kg/m) is {w / body:.2f} times the "
                          f"steel body's own {body:.2f} kg/m ({body / lbft:.2f} lb/ft: OD "
                          f"{od / 0.0254:g} in, ID {idd / 0.0254:g} in); expected the weight "
                          f"in air with the tool joints, {lo} to {hi} times the body's")
        # The effective density that gives the section the file's weight per length.
        rho = w / area
    item.update(OD=od, ID=idd, rho=rho,
                E=r.quantity(it, q, "E", "modulus", steel["E"], ">0"),
                G=r.quantity(it, q, "G", "modulus", steel["G"], ">0"))


def _fits(item, q, r, hole, bit):
    """The component fits the hole it sits in (the bit on bottom)."""
    md_bottom = hole[-1]["bottom"]
    top, bottom = md_bottom - item["bottom"] - item["length"], md_bottom - item["bottom"]
    width = item.get("gauge", item.get("OD"))
    key = "gauge" if "gauge" in item else "od"
    for j, h in enumerate(hole):
        above = hole[j - 1]["bottom"] if j else 0.0
        if above < bottom and h["bottom"] > top and width >= h["diameter"]:
            raise r.error(q + (key,), f"{width / 0.0254:g} in does not fit hole section "
                                      f"'{h['name']}' ({h['diameter'] / 0.0254:g} in); "
                                      f"expected {'an OD' if key == 'od' else 'a gauge'} "
                                      f"below the hole's diameter")
    if width >= hole[-1]["diameter"]:
        raise r.error(q + (key,), f"{width / 0.0254:g} in is not below the bottom hole's "
                                  f"{hole[-1]['diameter'] / 0.0254:g} in (the drilling model's "
                                  f"annulus along the whole string)")
    if item["bottom"] == 0 and "OD" in item and item["OD"] >= bit["diameter"]:
        raise r.error(q + ("od",), f"{item['OD'] / 0.0254:g} in is not below the bit's "
                                   f"{bit['diameter'] / 0.0254:g} in; expected the bit "
                                   f"wider than the component above it")


def _merge(items, stick_up):
    """Adjacent components of one name and body as one section, top to bottom;
    the top section takes up ``stick_up`` (the tally's difference from the MD,
    within :data:`MD_TOLERANCE`), so that the bit is exactly on bottom."""
    out = []
    keys = ("name", "OD", "ID", "rho", "E", "G")
    for it in items:
        if it["length"] == 0:
            continue
        s = dict(name=it["name"], length=it["length"],
                 **{k: it[k] for k in keys if k != "name"})
        if out and all(out[-1][k] == s[k] for k in keys):
            out[-1]["length"] += s["length"]
        else:
            out.append(s)
    out[-1]["length"] += stick_up
    return tuple(reversed(out))


def _origins(origin, r, n_hole, drilling):
    """Drilling option -> (field, line) of the file that set it."""
    for option, path in _SET_BY_WELL.items():
        head = path.split(" ")[0].replace("[-1]", f"[{n_hole - 1}]")
        parts = tuple(int(x) if x.isdigit() else x
                      for x in head.replace("[", ".").replace("]", "").split("."))
        origin[option] = (head, r.line(parts))
    for key in drilling:
        origin[key] = (dotted(("drilling", key)), r.line(("drilling", key)))
