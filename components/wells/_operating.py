"""The operating sections of a well file: mud, bit law, operating point,
schedule and the torque-and-drag settings (read by :mod:`.wellfile`)."""

from __future__ import annotations

from .units import KINDS

__all__ = ["mud", "bit_law", "operating", "schedule", "torque_drag", "BIT_LAW", "OPERATING",
           "SCHEDULE"]

#: Bit-law key -> kind (``law`` is the name).
BIT_LAW = {"law": None, "mu_static": "dimensionless", "mu_coulomb": "dimensionless",
           "gamma": "dimensionless", "rock_stiffness": "stiffness",
           "rock_damping": "damping", "band": "angular_rate"}
#: The velocity-weakening law's own coefficients.
VW_ONLY = ("mu_static", "mu_coulomb", "gamma")
#: Operating-point key -> (drilling option, kind).
OPERATING = {"rpm": ("rpm", "rotary_speed"), "wob": ("wob", "force"),
             "controller": ("controller", None),
             "top_drive_inertia": ("I_td", "inertia"),
             "K_factor": ("K_factor", "dimensionless"), "t_end": ("t_end", "time"),
             "off_bottom": ("off_bottom", "length")}
#: Schedule column -> kind (SI inside; rpm as rpm).
SCHEDULE = {"t": "time", "rpm": "rotary_speed", "wob": "force", "hook_load": "force",
            "rop": "speed"}


def mud(data, r):
    """The ``mud:`` section: density and the fluid damping per length."""
    p = ("mud",)
    r.mapping(data, p, ("density", "torsional_damping", "lateral_damping"),
              required=("density",))
    out = dict(density=r.quantity(data, p, "density", "density", sign=">=0"))
    for key in ("torsional_damping", "lateral_damping"):
        if key in data:
            out[key] = r.quantity(data, p, key, key, sign=">=0")
    return out


def bit_law(data, r):
    """The ``bit_law:`` section: the law's name and the coefficients given."""
    from bondgraph_components.bit_laws import BIT_LAWS
    p = ("bit_law",)
    r.mapping(data, p, tuple(BIT_LAW))
    out = dict(law=r.text(data, p, "law", "velocity_weakening", choices=BIT_LAWS))
    for key, kind in BIT_LAW.items():
        if kind is None or key not in data:
            continue
        if key in VW_ONLY and out["law"] != "velocity_weakening":
            raise r.error(p + (key,), f"{key} is a coefficient of the velocity-weakening "
                                      f"law; expected it only with law: velocity_weakening")
        out[key] = r.quantity(data, p, key, kind, sign=">0" if key in (
            "rock_stiffness", "band") else ">=0")
    return out


def operating(data, r):
    """The ``operating:`` section as drilling options (rpm, wob, controller, ...)."""
    p = ("operating",)
    r.mapping(data, p, tuple(OPERATING))
    out = {}
    for key, (option, kind) in OPERATING.items():
        if key not in data:
            continue
        if kind is None:
            # The drilling case knows its controllers (and refuses others at
            # this field's line); their module would import SymPy here.
            out[option] = r.text(data, p, key)
        else:
            out[option] = r.quantity(data, p, key, kind,
                                     sign=">0" if key in ("t_end", "top_drive_inertia",
                                                          "K_factor") else ">=0")
    return out


def torque_drag(data, r):
    """The ``torque_drag:`` section: settings of the torque-and-drag command."""
    p = ("torque_drag",)
    r.mapping(data, p, ("bit_torque", "friction_factors", "element_length"))
    out = {}
    if "bit_torque" in data:
        out["bit_torque"] = r.quantity(data, p, "bit_torque", "torque", sign=">=0")
    if "element_length" in data:
        out["element_length"] = r.quantity(data, p, "element_length", "length", sign=">0")
    if "friction_factors" in data:
        q = p + ("friction_factors",)
        mus = r.sequence(data["friction_factors"], q, "a list of friction factors")
        out["friction_factors"] = tuple(r.number(mus, q, j, sign=">=0")
                                        for j in range(len(mus)))
    return out


def schedule(data, r):
    """``{"t": [...], "rpm": [...], ...}`` from rows or columns (SI; rpm in rpm)."""
    p = ("schedule",)
    keys = tuple(SCHEDULE)
    if isinstance(data, list):
        r.sequence(data, p, "a list of rows {t, rpm, wob, hook_load, rop} or a mapping of "
                            "columns")
        columns = None
        for i, row in enumerate(data):
            r.mapping(row, p + (i,), keys, required=("t",))
            if columns is None:
                columns = [k for k in keys if k in row]
            missing = [k for k in columns if k not in row] + [k for k in row
                                                              if k not in columns]
            if missing:
                raise r.error(p + (i,), f"row without the same columns as the first "
                                        f"({', '.join(columns)}): {missing[0]!r}; expected "
                                        f"every row to give each column")
        out = {k: [r.quantity(row, p + (i,), k, SCHEDULE[k]) for i, row in enumerate(data)]
               for k in columns}
        where = [[p + (i, k) for i in range(len(data))] for k in columns]
    else:
        r.mapping(data, p, keys, required=("t",))
        out, where = {}, []
        n = None
        for k in keys:
            if k not in data:
                continue
            col = r.sequence(data[k], p + (k,), f"a list of {KINDS[SCHEDULE[k]][1]}")
            if n is not None and len(col) != n:
                raise r.error(p + (k,), f"{len(col)} values and t has {n}; expected one "
                                        f"value per time")
            n = len(col)
            out[k] = [r.quantity(col, p + (k,), j, SCHEDULE[k]) for j in range(len(col))]
            where.append([p + (k, j) for j in range(len(col))])
    if len(out) < 2:
        raise r.error(p, "only times; expected at least one of rpm, wob, hook_load, rop")
    t = out["t"]
    for j in range(1, len(t)):
        if t[j] < t[j - 1]:
            k = list(out).index("t")
            raise r.error(where[k][j], f"t = {t[j]:g} s after t = {t[j - 1]:g} s; expected "
                                       f"non-decreasing times (a step: two rows at one time)")
    for k, col in out.items():
        for j, v in enumerate(col):
            if v < 0:
                raise r.error(where[list(out).index(k)][j],
                              f"{v:g} is negative; expected {k} >= 0")
    feeds = [k for k in ("wob", "hook_load", "rop") if k in out]
    if len(feeds) > 1:
        raise r.error(p, f"both {feeds[0]} and {feeds[1]}; expected one of wob, hook_load, "
                         f"rop (each sets the block: its force or its motion)")
    # Where each cell is, for the drilling case's refusals (schedule['t'][3]).
    cells = {f"schedule[{k!r}][{j}]": w for k, col in zip(out, where)
             for j, w in enumerate(col)}
    return out, cells
