"""The drilling case on a well file: the options a well gives, overridden by
the caller's, with the refusals of the case traced back to the file's field
and line."""

from __future__ import annotations

import contextlib
import os
import re
from typing import TYPE_CHECKING

from bondgraph.exceptions import ParameterError

from .options import _options

if TYPE_CHECKING:
    from collections.abc import Collection, Iterator

    from bondgraph_components.wells.wellfile import Well

__all__ = ["along_hole_of", "well_options", "well_errors"]


def _well(well):
    from bondgraph_components.wells.wellfile import Well, read_well
    return well if isinstance(well, Well) else read_well(well)


def well_options(well: str | os.PathLike | Well, **overrides: object) -> tuple:
    """The drilling options of ``well`` with ``overrides`` over them, checked
    as the case checks them.

    Parameters
    ----------
    well : str, os.PathLike or Well
        A well file (:func:`bondgraph_components.wells.wellfile.read_well`) or a
        well read.
    **overrides
        Drilling options that win over the well's (``rpm=120``).

    Returns
    -------
    well : Well
    options : dict

    Raises
    ------
    WellFileError
        A malformed file, or an option of the file the case refuses (named by
        its field and line).
    ParameterError
        An override the case refuses.
    """
    w = _well(well)
    o = {**w.options(), **overrides}
    if "rpm" in overrides and overrides.get("omega") is None:
        o.pop("omega", None)
    if "along_hole" not in overrides and "along_hole" not in w.drilling:
        o["along_hole"] = along_hole_of(w, o.get("wob"))
    with well_errors(w, overrides):
        _options(dict(o))
    return w, o


#: Inclination [rad] below which a well is vertical for the dynamics (0.01°):
#: its side forces are then zero to within the drilling model's tolerances.
VERTICAL = 1.745e-4


def along_hole_of(well: Well, wob: float | None = None) -> dict | None:
    """The drilling case's ``along_hole`` option of ``well`` (note W6): the
    soft-string state of drilling on bottom at ``wob`` (default the well's)
    along its trajectory; None for a vertical well (the vertical model).

    Parameters
    ----------
    well : Well
    wob : float, optional
        Weight on bit [N].

    Returns
    -------
    dict or None
    """
    from bondgraph_components.drillstring.along_hole import from_torque_drag
    from bondgraph_components.wells.torque_drag import torque_and_drag
    traj = well.trajectory()
    if float(traj.inclination.max()) < VERTICAL:
        return None
    wob = float(well.operating.get("wob", 0.0) if wob is None else wob)
    result = torque_and_drag(traj, well.layout(), well.hole_sections(), "rotate_on_bottom",
                             wob=wob)
    return from_torque_drag(result, traj).as_option()


@contextlib.contextmanager
def well_errors(well: Well, overrides: Collection[str] = ()) -> Iterator[None]:
    """Re-raise a ParameterError that names an option the well set as a
    :class:`~bondgraph_components.wells.wellfile.WellFileError` at the option's
    field and line (an override's own refusal is left as it is).

    Parameters
    ----------
    well : Well
        The well whose options are in use.
    overrides : collection of str
        Options the caller gave over the well's (their refusals are the caller's).
    """
    from bondgraph_components.wells.wellfile import WellFileError
    try:
        yield
    except WellFileError:
        raise
    except ParameterError as exc:
        text = str(exc)
        # A schedule's cell (schedule['t'][3]) is a row of the file's schedule.
        for cell in re.findall(r"schedule\['\w+'\]\[\d+\]", text):
            where = well.where(cell)
            if where is not None and "schedule" not in overrides:
                raise WellFileError(f"the drilling case refuses it: {text}",
                                    source=well.source, field=where[0],
                                    line=where[1]) from exc
        named = re.findall(r"\b([A-Za-z_]\w*)=", text) + re.findall(r"'([A-Za-z_]\w*)'", text)
        for name in named:
            where = well.where(name)
            if where is not None and name not in overrides:
                field, line = where
                raise WellFileError(f"the drilling case refuses it: {text}",
                                    source=well.source, field=field, line=line) from exc
        raise
