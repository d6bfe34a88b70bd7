"""``bondgraph estimate``: the bit's speed, stick-slip severity and period from
a CSV of surface measurements (:func:`bondgraph_models.downhole.estimate_bit_speed`).

The CSV (``timeseries.csv`` of ``bondgraph run drilling`` is one): a header of
column names and their units, either as a second row (names, then units) or
in the names (``surface_speed [rpm]``); then one row per sample, comma
separated. Columns, in any order (others are ignored):

============================  ================  ===============================
column (or alias)             units             what
============================  ================  ===============================
``time`` (``t``)              s                 strictly increasing
``surface_speed``             rpm, rad/s        the top drive's speed
(``top_speed``)
``surface_torque``            kN m, N m         the top drive's motor torque
(``top_torque``)
``hook_load`` (optional)      kN, N             reported (its mean), not used
============================  ================  ===============================

Empty or ``nan`` cells are gaps (bridged up to ``max_gap`` seconds, module
:mod:`bondgraph_models.downhole`). A file that lacks a column or a unit,
has a unit not in the table, a cell that is not a number, or times that do
not increase is refused by name, and nothing is written.

The string is described by the drilling options (``--set sections=...``,
``bha_inertia``, ``I_td``, ``damping_ratios``, ``mud_density``; the default
well by default); the estimator's settings by ``--set elements=30``,
``speed_noise=...`` [rad/s], ``torque_noise=...`` [N m], ``bit_walk=...``
[N m/sqrt(s)], ``window=0.5``, ``max_gap=1.0`` [s]. Written to ``--out``
(default ``out/estimate``): ``estimate.csv`` (time [s], estimated bit speed
[rpm], bit torque and string torque at the top [kN m]) and ``estimate.json``
(the statistics, with their units, the settings and the input file).
"""

from __future__ import annotations

import csv
import json
import math
import os
import re

import numpy as np

from bondgraph.exceptions import ParameterError

__all__ = ["COLUMNS", "read_surface_csv", "estimate_file", "main"]

#: Column -> (aliases, {unit: factor to SI}, required).
COLUMNS = {
    "time": (("time", "t"), {"s": 1.0}, True),
    "surface_speed": (("surface_speed", "top_speed"),
                      {"rpm": math.pi / 30.0, "rad/s": 1.0}, True),
    "surface_torque": (("surface_torque", "top_torque"),
                       {"kN m": 1e3, "kNm": 1e3, "kN.m": 1e3, "N m": 1.0, "Nm": 1.0,
                        "N.m": 1.0}, True),
    "hook_load": (("hook_load",), {"kN": 1e3, "N": 1.0}, False),
}

#: Settings of the estimator (the rest of ``--set`` are drilling options).
ESTIMATOR = ("elements", "speed_noise", "torque_noise", "bit_walk", "window", "max_gap")


def _number(text, path, row, column):
    s = text.strip()
    if s == "" or s.lower() == "nan":
        return math.nan
    try:
        v = float(s)
    except ValueError:
        raise ParameterError(f"surface data {path}: row {row}, column '{column}' is {text!r}; "
                             f"expected a number (or an empty cell or nan for a gap)") from None
    if math.isinf(v):
        raise ParameterError(f"surface data {path}: row {row}, column '{column}' is {text!r}; "
                             f"expected a finite number")
    return v


def read_surface_csv(path: str) -> dict:
    """The columns of a surface-data CSV in SI units (module docstring).

    Parameters
    ----------
    path : str
        The CSV file.

    Returns
    -------
    dict
        ``time`` [s], ``surface_speed`` [rad/s], ``surface_torque`` [N m],
        ``hook_load`` [N] or None: arrays (NaN for a gap).

    Raises
    ------
    ParameterError
        A missing column or unit, an unknown unit, a cell that is not a number.
    OSError
        The file cannot be read.
    """
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    if len(rows) < 2:
        raise ParameterError(f"surface data {path}: {len(rows)} rows; expected a header of "
                             f"column names and units, then the samples")
    names = [c.strip() for c in rows[0]]
    inline = [re.fullmatch(r"(.*?)\s*\[(.*)\]", n) for n in names]
    if all(m is not None for m in inline):
        names = [m.group(1).strip() for m in inline]
        units = [m.group(2).strip() for m in inline]
        body, first = rows[1:], 2
    else:
        units = [c.strip() for c in rows[1]] + [""] * (len(names) - len(rows[1]))
        body, first = rows[2:], 3
        if units and all(_looks_numeric(u) for u in units if u):
            raise ParameterError(f"surface data {path}: no units: expected a second header "
                                 f"row of units (or 'name [unit]' column names), e.g. "
                                 f"'s,rpm,kN m'")
    out = {}
    for key, (aliases, factors, required) in COLUMNS.items():
        found = [i for i, n in enumerate(names) if n in aliases]
        if not found:
            if required:
                raise ParameterError(f"surface data {path}: no column '{key}' (or "
                                     f"{', '.join(repr(a) for a in aliases[1:]) or 'alias'}); "
                                     f"the columns are {names}; expected {_required()}")
            out[key] = None
            continue
        i = found[0]
        unit = units[i] if i < len(units) else ""
        if unit not in factors:
            raise ParameterError(f"surface data {path}: column '{names[i]}' has the unit "
                                 f"{unit!r}; expected one of {sorted(factors)}")
        col = np.array([_number(r[i] if i < len(r) else "", path, first + j, names[i])
                        for j, r in enumerate(body)], dtype=float)
        out[key] = col * factors[unit]
    if np.any(np.isnan(out["time"])):
        bad = int(np.nonzero(np.isnan(out["time"]))[0][0])
        raise ParameterError(f"surface data {path}: row {first + bad} has no time; expected "
                             f"a time in every row")
    return out


def _looks_numeric(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


def _required():
    return ", ".join(f"'{k}' [{'|'.join(f)}]" for k, (_, f, req) in COLUMNS.items() if req)


def estimate_file(path: str, out_dir: str | None = None, **settings) -> dict:
    """Estimate the bit speed from the surface-data CSV ``path``; write
    ``estimate.csv`` and ``estimate.json`` to ``out_dir`` (nothing when it is
    None, or when the data are refused).

    Parameters
    ----------
    path : str
        The CSV (module docstring).
    out_dir : str, optional
        Where to write.
    **settings
        Drilling options describing the string and the drive
        (:data:`bondgraph_models.drilling.DEFAULTS`), and the estimator's
        settings :data:`ESTIMATOR`.

    Returns
    -------
    dict
        The summary written to ``estimate.json``, and under ``"estimate"``
        the arrays of :func:`~bondgraph_models.downhole.estimate_bit_speed`.
    """
    from ..downhole import estimate_bit_speed
    from .options import _options, layout_for
    est_kw = {k: settings.pop(k) for k in list(settings) if k in ESTIMATOR}
    o = _options(settings)
    layout = layout_for(o)
    data = read_surface_csv(path)
    ratios = o["damping_ratios"][3]
    est = estimate_bit_speed(data["time"], data["surface_speed"], data["surface_torque"],
                             layout, I_td=float(o["I_td"]), damping_ratios=ratios,
                             band=float(o["band"]), **est_kw)
    stats = est["statistics"]
    hook = data["hook_load"]
    summary = dict(
        input=os.path.abspath(path), samples=int(data["time"].size), dt=est["dt"],
        gaps=est["gaps"], bit_speed=stats,
        hook_load_mean=None if hook is None else float(np.nanmean(hook)),
        noise=est["noise"], settings=dict(est_kw, I_td=float(o["I_td"]),
                                          damping_ratios=list(np.atleast_1d(ratios)),
                                          sections=o["sections"]),
        units={"dt": "s", "bit_speed.mean": "rad/s", "bit_speed.min": "rad/s",
               "bit_speed.max": "rad/s", "bit_speed.stick_slip_severity": "-",
               "bit_speed.stick_time_fraction": "-", "bit_speed.dominant_period": "s",
               "bit_speed.breakaway_time": "s", "bit_speed.speed_sigma": "rad/s",
               "hook_load_mean": "N",
               "noise.speed": "rad/s", "noise.torque": "N m", "noise.bit_walk": "N m/s^0.5"})
    if out_dir is not None:
        from bondgraph.results import atomic_write
        os.makedirs(out_dir, exist_ok=True)
        with atomic_write(os.path.join(out_dir, "estimate.csv")) as fh:
            fh.write("time,bit_speed,bit_torque,string_torque\ns,rpm,kN m,kN m\n")
            for row in zip(est["t"], est["bit_speed"] * 30.0 / math.pi, est["bit_torque"] / 1e3,
                           est["string_torque"] / 1e3):
                fh.write(",".join(f"{v:.10g}" for v in row) + "\n")
        with atomic_write(os.path.join(out_dir, "estimate.json")) as fh:
            json.dump(_plain(summary), fh, indent=2)
            fh.write("\n")
    return dict(summary, estimate=est)


def _plain(obj):
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


DESCRIPTION = ("Estimate the bit speed, stick-slip severity and period from a CSV of "
               "surface measurements (top-drive speed and motor torque).")
EPILOG = "The CSV format: see python -m pydoc bondgraph_models.drilling.estimate."


def add_arguments(parser) -> None:
    """The arguments of ``bondgraph estimate`` (on ``parser``, an
    :class:`argparse.ArgumentParser`)."""
    parser.add_argument("csv", metavar="FILE.csv", help="surface data (time, surface_speed, "
                                                       "surface_torque[, hook_load])")
    parser.add_argument("--out", metavar="DIR", default=os.path.join("out", "estimate"),
                        help="output directory (default out/estimate)")
    parser.add_argument("--set", action="append", metavar="NAME=VALUE",
                        help="a drilling option describing the string, or an estimator "
                             "setting (elements, speed_noise, torque_noise, bit_walk, "
                             "window, max_gap); may repeat")


def command(args) -> int:
    """Run ``bondgraph estimate`` on parsed ``args``; print what was estimated.

    Returns
    -------
    int
        0; a library error is raised (the command line prints it).
    """
    import sys

    from bondgraph.resolve import parse_settings
    s = estimate_file(args.csv, args.out, **parse_settings(args.set))
    b = s["bit_speed"]
    period = f", period {b['dominant_period']:.2f} s" if b["dominant_period"] else ""
    sys.stdout.write(
        f"Bit speed estimated from {s['samples']} samples of {args.csv} (step {s['dt']:.3g} s, "
        f"{s['gaps']} without a speed):\n"
        f"  mean {b['mean']:.3f} rad/s ({b['mean'] * 30 / math.pi:.1f} rpm), min "
        f"{b['min']:.3f}, max {b['max']:.3f}; stick-slip severity "
        f"{b['stick_slip_severity']:.3f}{period}, stuck {100 * b['stick_time_fraction']:.1f} % "
        f"of the time (last {100 * s['settings'].get('window', 0.5):.0f} % of the record)\n"
        f"  estimate.csv and estimate.json in {args.out}/\n")
    return 0


def main(argv=None) -> int:
    """``bondgraph estimate FILE.csv [--out DIR] [--set name=value ...]``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``estimate``.

    Returns
    -------
    int
        0; a library error is raised (the command line prints it).
    """
    import argparse
    parser = argparse.ArgumentParser(prog="bondgraph estimate", description=DESCRIPTION,
                                     epilog=EPILOG)
    add_arguments(parser)
    return command(parser.parse_args(argv))
