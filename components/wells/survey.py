"""Reading a survey from a CSV file: measured depth, inclination and azimuth
under a header, in metres or feet and degrees.

The header names the columns (case-insensitive; extra columns are ignored)::

    MD (ft), Inc (deg), Azi (deg)
    0, 0, 0
    1500, 0, 0
    ...

Accepted names: ``MD``, ``Measured Depth``, ``Depth``, ``DMEA``; ``INC``, ``Incl``,
``Inclination``, ``Dev``; ``AZI``, ``Az``, ``Azm``, ``Azimuth``. A unit follows the
name in parentheses or brackets (``MD [m]``) or after an underscore (``md_ft``).
The length unit may be given instead by ``length_unit``; a file whose MD has no
unit and no ``length_unit`` is refused rather than guessed (metres and feet differ
by 3.3 times). Angles are degrees (a unit other than degrees is refused). Blank lines
and lines starting with ``#`` are skipped; the delimiter is a comma, a semicolon, a
tab or white space, as the header uses. Nothing is written.
"""

from __future__ import annotations

import csv
import os
import re

import numpy as np

from .trajectory import SurveyError, Trajectory, validate_survey

__all__ = ["read_survey_csv", "LENGTH_UNITS"]

#: Metres per unit.
LENGTH_UNITS = {"m": 1.0, "metre": 1.0, "metres": 1.0, "meter": 1.0, "meters": 1.0,
                "ft": 0.3048, "feet": 0.3048, "foot": 0.3048,
                # The US survey foot, still on many onshore US surveys.
                "usft": 1200.0 / 3937.0, "us ft": 1200.0 / 3937.0, "ftus": 1200.0 / 3937.0}
_ANGLE_UNITS = {"deg", "degree", "degrees", "°", "dega"}
_ALIASES = {
    "md": {"md", "measureddepth", "depth", "dmea", "mdepth"},
    "inc": {"inc", "incl", "inclination", "dev", "deviation"},
    "azi": {"azi", "az", "azm", "azim", "azimuth"},
}
_ROLE_NAMES = {"md": "MD", "inc": "inclination", "azi": "azimuth"}
_HEAD = re.compile(r"^\s*(?P<name>.*?)\s*(?:[(\[]\s*(?P<unit>[^)\]]*?)\s*[)\]])?\s*$")


def _split(line: str, delimiter):
    if delimiter is None:
        return line.split()
    return next(csv.reader([line], delimiter=delimiter))


def _parse_header(cell: str):
    """``(role or None, unit or None)`` of a header cell."""
    m = _HEAD.match(cell)
    name, unit = m.group("name"), m.group("unit")
    key = re.sub(r"[\s_.\-]+", "", name.lower())
    if key not in {a for aliases in _ALIASES.values() for a in aliases} and unit is None:
        # "md_ft", "inc_deg": the unit after an underscore.
        head, sep, tail = name.rpartition("_")
        if sep and tail.lower() in LENGTH_UNITS.keys() | _ANGLE_UNITS:
            key, unit = re.sub(r"[\s_.\-]+", "", head.lower()), tail
    for role, aliases in _ALIASES.items():
        if key in aliases:
            return role, (unit.strip().lower() if unit else None)
    return None, None


def _length_factor(text, where):
    factor = LENGTH_UNITS.get(text.strip().lower().replace(".", ""))
    if factor is None:
        raise SurveyError(f"{where}: length unit {text!r}; expected one of m, ft, usft",
                          field="MD", value=text, expected="m, ft or usft")
    return factor


def read_survey_csv(path: str | os.PathLike, *, length_unit: str | None = None,
                    name: str | None = None) -> Trajectory:
    """Read a survey file into a :class:`~bondgraph_components.wells.trajectory.Trajectory`.

    Parameters
    ----------
    path : str or path-like
        The CSV file (see the module docstring for its form).
    length_unit : {"m", "ft", "usft"} or None
        The MD unit when the header does not state it; if both do, they must agree.
    name : str or None
        The trajectory's label (default: the file's name without extension).

    Returns
    -------
    Trajectory
        With MD in metres.

    Raises
    ------
    SurveyError
        A missing or repeated column, an unknown unit, a cell that is not a number, a
        short row, or a station the trajectory refuses; the message names the file, the
        line (1-based) and the column.
    """
    path = os.fspath(path)
    label = os.path.basename(path)
    name = os.path.splitext(label)[0] if name is None else name
    with open(path, encoding="utf-8-sig", newline="") as fh:
        lines = fh.read().splitlines()
    content = [(k + 1, line) for k, line in enumerate(lines)
               if line.strip() and not line.lstrip().startswith("#")]
    if not content:
        raise SurveyError(f"{label}: no header line; expected a header naming MD, INC, AZI")
    head_no, head = content[0]
    delimiter = next((d for d in (",", ";", "\t") if d in head), None)
    cells = [c.strip() for c in _split(head, delimiter)]
    cols, units = {}, {}
    for j, cell in enumerate(cells):
        role, unit = _parse_header(cell)
        if role is None:
            continue
        if role in cols:
            raise SurveyError(f"{label}, line {head_no}: columns {cells[cols[role]]!r} and "
                              f"{cell!r} both read as the {_ROLE_NAMES[role]}; expected one",
                              field=cell)
        cols[role], units[role] = j, unit
    missing = [_ROLE_NAMES[r] for r in _ALIASES if r not in cols]
    if missing:
        raise SurveyError(f"{label}, line {head_no}: header {cells!r} has no "
                          f"{' and no '.join(missing)} column; expected MD, INC and AZI "
                          f"(or their aliases)", expected="MD, INC, AZI")
    for role in ("inc", "azi"):
        if units[role] is not None and units[role] not in _ANGLE_UNITS:
            raise SurveyError(f"{label}, line {head_no}, column {cells[cols[role]]!r}: unit "
                              f"{units[role]!r}; expected degrees", field=cells[cols[role]],
                              value=units[role], expected="deg")
    where = f"{label}, line {head_no}, column {cells[cols['md']]!r}"
    factor = None if units["md"] is None else _length_factor(units["md"], where)
    if length_unit is not None:
        given = _length_factor(str(length_unit), f"{label}: length_unit")
        if factor is not None and given != factor:
            raise SurveyError(f"{where}: the header says {units['md']!r} but "
                              f"length_unit={length_unit!r}; expected them to agree",
                              field="MD", value=length_unit, expected=units["md"])
        factor = given
    if factor is None:
        raise SurveyError(f"{where}: no length unit; expected one in the header (\"MD (m)\", "
                          f"\"MD [ft]\") or length_unit='m' or 'ft'", field="MD",
                          expected="a length unit")

    need = max(cols.values()) + 1
    data, line_of = [], []
    for line_no, line in content[1:]:
        row = _split(line, delimiter)
        if len(row) < need:
            raise SurveyError(f"{label}, line {line_no}: {len(row)} field(s); expected at least "
                              f"{need} (up to column {cells[need - 1]!r})", station=len(data))
        values = []
        for role in ("md", "inc", "azi"):
            text = row[cols[role]].strip()
            try:
                values.append(float(text))
            except ValueError:
                raise SurveyError(f"{label}, line {line_no}, column {cells[cols[role]]!r}: "
                                  f"{text!r}; expected a number", station=len(data),
                                  field=cells[cols[role]], value=text,
                                  expected="a number") from None
        data.append(values)
        line_of.append(line_no)
    arr = np.array(data, dtype=float).reshape(-1, 3)
    column = {"md": cells[cols["md"]], "inclination": cells[cols["inc"]],
              "azimuth": cells[cols["azi"]], "dogleg": cells[cols["inc"]]}
    try:
        md, inc, azi = validate_survey(arr[:, 0] * factor, arr[:, 1], arr[:, 2], name)
        return Trajectory(md, inc, azi, name=name)
    except SurveyError as err:
        if err.station is None or not line_of:
            raise SurveyError(f"{label}: {err}", expected=err.expected) from None
        value, expected = err.value, err.expected
        if err.field == "md" and isinstance(value, float):
            value = value / factor              # as written in the file
            if err.station and value >= 0:
                k = err.station
                expected = (f"> {float(arr[k - 1, 0])!r}, the MD on line {line_of[k - 1]} (MD "
                            f"strictly increasing)")
        raise SurveyError(
            f"{label}, line {line_of[err.station]}, column {column.get(err.field, err.field)!r}: "
            f"{value!r}; expected {expected}", station=err.station, field=err.field,
            value=value, expected=expected) from None
