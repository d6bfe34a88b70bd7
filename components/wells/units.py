"""Field units for well files: the project's pint registry and the reading
of one value (``"12.25 in"``, ``"19.5 lb/ft"``, ``"10 ppg"``, ``"3 deg/30 m"``)
as a number in the unit the library uses inside.

A value is a plain number or a string ``"<number> <unit>"``. A plain number
is in the field's own unit (:data:`KINDS`): SI for every quantity (m, N, N m,
kg/m^3, kg/m, s, m/s, ...), except the three fields drillers never give in SI
and that the library keeps in their customary units: rotary speeds in rpm,
angles in degrees and build rates in degrees per 30 m.

pint is imported when the first value with a unit is read (a well file in
plain numbers needs none of it). Units pint lacks are defined here: ``ppg``
(pounds per US gallon, the mud weight), ``sg`` (specific gravity: kg/L) and
``lbm``. Two readings of pint's own parser are corrected, because a driller
writes them and pint would read them wrongly without a word:

* a mixed fraction ``"8 1/2 in"`` (pint reads ``8 * 1 / 2``, i.e. 4 in) is
  read as 8.5 in;
* a rate per a length ``"3 deg/30 m"`` or ``"3 deg/100 ft"`` (pint reads
  ``(3 deg / 30) * m``) is read as per 30 m.

Any other bare number inside the unit is refused, as are speeds in Hz or
``1/s`` (pint takes a radian as 1, so 1 Hz would become 9.55 rpm, not 60).
"""

from __future__ import annotations

import difflib
import math
import re

from typing import TYPE_CHECKING

from bondgraph.checks import is_number

if TYPE_CHECKING:
    import pint

__all__ = ["KINDS", "UnitProblem", "registry", "to_internal", "describe_dimension"]


class UnitProblem(ValueError):
    """A value that is not a quantity of the kind expected (the well-file
    reader adds the field, its line and the file)."""


#: Kind -> (the unit inside, what is expected, common units for a hint).
KINDS = {
    "length": ("m", "a length, e.g. '5000 ft', '1500 m' or '12.25 in'",
               ("m", "ft", "in", "mm", "cm", "km")),
    "force": ("N", "a force, e.g. '25 klbf', '100 kN' or '97347 N'",
              ("N", "kN", "lbf", "klbf", "kip", "kgf", "tf")),
    "torque": ("N*m", "a torque, e.g. '15000 ft*lbf' or '20 kN*m'",
               ("N*m", "kN*m", "ft*lbf", "klbf*ft")),
    "density": ("kg/m^3", "a density, e.g. '10 ppg', '1.2 sg' or '1200 kg/m^3'",
                ("kg/m^3", "ppg", "sg", "g/cm^3", "lb/ft^3")),
    "linear_weight": ("kg/m", "a weight per length, e.g. '19.5 lb/ft' or '29 kg/m'",
                      ("kg/m", "lb/ft", "lbf/ft", "N/m")),
    "rotary_speed": ("rpm", "a rotary speed, e.g. '120 rpm' or '12.6 rad/s'",
                     ("rpm", "rad/s")),
    "angle": ("deg", "an angle, e.g. '60 deg' or '1.05 rad'", ("deg", "rad")),
    "build_rate": ("deg/(30 m)", "a build rate, e.g. '3 deg/30 m' or '3 deg/100 ft'",
                   ("deg/30 m", "deg/100 ft")),
    "time": ("s", "a time, e.g. '30 s' or '2 min'", ("s", "min", "h")),
    "speed": ("m/s", "a rate of penetration, e.g. '20 m/h' or '60 ft/h'",
              ("m/s", "m/h", "ft/h")),
    "mass": ("kg", "a mass, e.g. '500 kg' or '1100 lb'", ("kg", "lb", "t")),
    "inertia": ("kg*m^2", "a moment of inertia, e.g. '6 kg*m^2'", ("kg*m^2", "lb*ft^2")),
    "modulus": ("Pa", "a modulus, e.g. '200 GPa' or '29e6 psi'", ("Pa", "GPa", "psi")),
    "stiffness": ("N/m", "a stiffness, e.g. '1e8 N/m'", ("N/m", "kN/mm", "lbf/in")),
    "damping": ("N*s/m", "a damping coefficient, e.g. '1e6 N*s/m'", ("N*s/m",)),
    "angular_rate": ("rad/s", "an angular speed, e.g. '0.001 rad/s'", ("rad/s", "rpm")),
    "torsional_damping": ("N*m*s/m", "a torque per unit spin rate and length, e.g. "
                          "'2 N*m*s/m'", ("N*m*s/m",)),
    "lateral_damping": ("N*s/m^2", "a force per unit speed and length, e.g. '50 N*s/m^2'",
                        ("N*s/m^2",)),
    "dimensionless": ("", "a number without a unit", ()),
}

#: Units of angle a rotary speed must name (see the module docstring).
_ANGLES = ("radian", "degree", "revolution", "turn", "revolutions_per_minute",
           "revolutions_per_second", "arcminute", "arcsecond", "grade")

_REGISTRY = []


def registry() -> pint.UnitRegistry:
    """The project's pint registry (created once, with :data:`KINDS`' extra units).

    Returns
    -------
    pint.UnitRegistry
    """
    if not _REGISTRY:
        import pint
        ureg = pint.UnitRegistry()
        # The mud weight: pounds per US liquid gallon (pint's gallon), 1 ppg =
        # 119.826 kg/m^3; specific gravity as kilograms per litre.
        ureg.define("ppg = pound / gallon")
        ureg.define("sg = kilogram / liter")
        ureg.define("lbm = pound")
        _REGISTRY.append(ureg)
    return _REGISTRY[0]


_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_LEADING = re.compile(rf"^\s*({_NUMBER})(?:\s+(\d+)\s*/\s*(\d+)(?![\d.]))?\s*(.*?)\s*$")
_FRACTION = re.compile(r"^\s*([+-]?)(\d+)\s*/\s*(\d+)(?![\d.])\s*(.*?)\s*$")
# "/ 30 m", "/100ft": a rate per a length written with its count.
_PER_COUNT = re.compile(rf"/\s*({_NUMBER})\s*([A-Za-z_]+)")
# Digits allowed inside a unit: exponents (m^3, m**3) and the counts above.
_EXPONENT = re.compile(r"(\^|\*\*)\s*[+-]?\d+(\.\d+)?")


def _split(text):
    """``(magnitude, unit text)`` of ``"<number> [a/b] <unit>"`` or ``"a/b <unit>"``."""
    m = _FRACTION.match(text)
    if m:
        sign, num, den, unit = m.groups()
        if float(den) == 0:
            raise UnitProblem(f"{text!r}: a fraction over 0")
        return (-1.0 if sign == "-" else 1.0) * float(num) / float(den), unit
    m = _LEADING.match(text)
    if not m:
        raise UnitProblem(f"{text!r} does not start with a number")
    number, num, den, unit = m.groups()
    value = float(number)
    if num is not None:
        if float(den) == 0:
            raise UnitProblem(f"{text!r}: a fraction over 0")
        sign = -1.0 if number.startswith("-") else 1.0
        value += sign * float(num) / float(den)
    return value, unit


def _unit_expression(unit, text):
    """The unit text as pint reads it, counts of a rate in parentheses."""
    unit = _PER_COUNT.sub(lambda m: f"/ ({m.group(1)} {m.group(2)})", unit)
    stripped = _EXPONENT.sub("", re.sub(r"\(\s*" + _NUMBER + r"\s*[A-Za-z_]+\s*\)", "", unit))
    if re.search(r"\d", stripped):
        raise UnitProblem(f"{text!r}: a number inside the unit {unit!r} that is neither an "
                          f"exponent nor the count of a rate ('3 deg/30 m'); expected "
                          f"'<number> <unit>', a mixed fraction as '8 1/2 in'")
    return unit


def describe_dimension(dimensionality: object) -> str:
    """A quantity's kind in words (``"a force"``) from its pint dimensionality.

    Parameters
    ----------
    dimensionality : pint dimensionality
        What ``Quantity.dimensionality`` gives.

    Returns
    -------
    str
    """
    ureg = registry()
    for kind, (unit, _, _) in KINDS.items():
        if kind in ("build_rate", "angle", "rotary_speed", "angular_rate", "dimensionless"):
            continue
        if ureg.Quantity(unit).dimensionality == dimensionality:
            return KINDS[kind][1].split(",")[0]
    if not dict(dimensionality):
        return "a number without dimension"
    return f"a quantity of dimension {dimensionality}"


def _describe(q):
    """What ``q`` is, in words; an angle (pint: dimensionless) named as one."""
    if any(n in _ANGLES for n in dict(q._units)):
        dims = dict(q.dimensionality)
        if not dims:
            return "an angle"
        if dims == {"[time]": -1}:
            return "a rotary speed"
        if dims == {"[length]": -1}:
            return "a build rate (an angle per length)"
    return describe_dimension(q.dimensionality)


def _hint(unit, kind):
    words = re.findall(r"[A-Za-z_]+", unit)
    options = [u for u in KINDS[kind][2] if re.fullmatch(r"[A-Za-z_]+", u)]
    for w in words:
        close = difflib.get_close_matches(w, options, 1, 0.6)
        if close:
            return f" (did you mean {close[0]!r}?)"
    return ""


def to_internal(value: float | str, kind: str) -> float:
    """``value`` (a number, or a string with a unit) as a float in the unit
    of ``kind`` used inside (:data:`KINDS`).

    Parameters
    ----------
    value : float, int or str
        A plain number (already in that unit) or ``"<number> <unit>"``.
    kind : str
        A key of :data:`KINDS`.

    Returns
    -------
    float
        Finite.

    Raises
    ------
    UnitProblem
        Not a number, NaN or infinite, an unknown unit, or a unit of another
        kind (a length where a force is expected).
    """
    unit_inside, expected, _ = KINDS[kind]
    if isinstance(value, bool) or value is None:
        raise UnitProblem(f"{value!r} is not a number; expected {expected}")
    if is_number(value):
        v = float(value)
        if not math.isfinite(v):
            raise UnitProblem(f"{value!r} is not a finite number; expected {expected}")
        return v
    if not isinstance(value, str):
        raise UnitProblem(f"{value!r} is not a number; expected {expected}")
    text = value.strip()
    if text.lower().lstrip("+-") in ("nan", "inf", "infinity", ".nan", ".inf"):
        raise UnitProblem(f"{value!r} is not a finite number; expected {expected}")
    magnitude, unit = _split(text)
    if not math.isfinite(magnitude):
        raise UnitProblem(f"{value!r} is not a finite number; expected {expected}")
    if not unit:
        return magnitude
    if kind == "dimensionless":
        raise UnitProblem(f"{value!r} has a unit; expected {expected}")
    expression = _unit_expression(unit, text)
    ureg = registry()
    import pint
    try:
        q = ureg.Quantity(expression)
    except pint.UndefinedUnitError as exc:
        raise UnitProblem(f"{value!r}: unknown unit {str(exc).split(chr(39))[1]!r}"
                          f"{_hint(unit, kind)}; expected {expected}") from None
    except Exception:      # pint's tokenizer raises what it likes on a malformed unit
        raise UnitProblem(f"{value!r}: cannot read the unit {unit!r}; expected "
                          f"{expected}") from None
    if not isinstance(q, ureg.Quantity):
        q = ureg.Quantity(q)
    q = q * magnitude
    target = ureg.Quantity(unit_inside)
    if kind == "linear_weight" and q.dimensionality == ureg.Quantity("N/m").dimensionality:
        # A weight per length in force units: the mass per length it weighs
        # at standard gravity (the layout's g = 9.81 m/s^2 is within 0.03 %).
        q = q / ureg.Quantity("standard_gravity")
    if q.dimensionality != target.dimensionality:
        raise UnitProblem(f"{value!r} is {_describe(q)}; expected {expected}")
    if kind in ("rotary_speed", "angular_rate") and not any(n in _ANGLES
                                                         for n in dict(q._units)):
        raise UnitProblem(f"{value!r}: a frequency without an angle ({unit}) is ambiguous "
                          f"as a rotary speed (pint takes 1 Hz as 1 rad/s); expected "
                          f"{expected}")
    if kind == "angle" and not any(n in _ANGLES for n in dict(q._units)):
        raise UnitProblem(f"{value!r} is {_describe(q)}; expected {expected}")
    v = float((q / target).to("dimensionless").magnitude)
    if not math.isfinite(v):
        raise UnitProblem(f"{value!r} is not a finite number; expected {expected}")
    return v
