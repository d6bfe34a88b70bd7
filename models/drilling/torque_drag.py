"""``bondgraph torque-drag WELL``: the soft-string torque and drag of a well
file (:mod:`bondgraph_components.wells.torque_drag`), written as a summary,
tables and figures.

For each operation (tripping in and out, rotating off and on bottom, sliding)
the hook load, surface torque, largest side force and its depth, the
neutral point and the buckling flags (sinusoidal, helical: by depth and
section); the axial force, torque and side force along the string; the
drag ("broomstick") chart of hook load against bit depth for several friction
factors. Everything is computed before anything is written: a well or a
setting that is refused leaves the output folder as it was.

The well file's optional ``torque_drag:`` section gives ``bit_torque`` (on
bottom, default 0), ``friction_factors`` (the chart's lines, default 0.1 to
0.4) and ``element_length`` (default 1 m); the command line's options win.
"""

from __future__ import annotations

import json
import os
import sys
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import argparse
    from collections.abc import Sequence

    from bondgraph_components.wells.wellfile import Well

__all__ = ["torque_drag", "add_parser", "format_summary", "FRICTION_FACTORS", "UNITS"]

#: The drag chart's friction factors unless the well or the caller says otherwise.
FRICTION_FACTORS = (0.1, 0.2, 0.3, 0.4)

#: Units of the summary's numbers, by key.
UNITS = {"hook_load": "N", "surface_torque": "N m", "max_side_force": "N/m",
         "max_side_force_md": "m (MD)", "neutral_point": "m (MD)", "bit_depth": "m (MD)",
         "wob": "N", "bit_torque": "N m", "drag_chart.depths": "m (MD)",
         "drag_chart.hook_load": "N", "drag_chart.surface_torque": "N m",
         "drag_chart.free_weight": "N"}


def _settings(well, bit_torque, friction_factors, element_length, wob):
    td = dict(getattr(well, "torque_drag", {}) or {})
    out = dict(bit_torque=td.get("bit_torque", 0.0),
               friction_factors=tuple(td.get("friction_factors", FRICTION_FACTORS)),
               element_length=td.get("element_length", 1.0),
               wob=well.operating.get("wob", 0.0))
    for name, value in (("bit_torque", bit_torque), ("element_length", element_length),
                        ("wob", wob)):
        if value is not None:
            out[name] = value
    if friction_factors is not None:
        out["friction_factors"] = tuple(friction_factors)
    return out


def torque_drag(well: str | os.PathLike | Well, out_dir: str = "out/torque-drag", *,
                bit_torque: float | None = None,
                friction_factors: Sequence[float] | None = None,
                element_length: float | None = None, wob: float | None = None) -> dict:
    """Torque and drag of ``well``; write ``summary.json``, ``profiles.csv``,
    ``drag_chart.csv``, ``profiles.png`` and ``drag_chart.png`` to ``out_dir``.

    Parameters
    ----------
    well : str, os.PathLike or Well
        A well file or a read well.
    out_dir : str
        Output folder (made when missing).
    bit_torque : float, optional
        Torque at the bit on bottom [N m] (default: the well's, else 0).
    friction_factors : sequence of float, optional
        The drag chart's friction factors (default: the well's, else 0.1 to 0.4).
    element_length : float, optional
        Element length [m] (default: the well's, else 1 m).
    wob : float, optional
        Weight on bit on bottom [N] (default: the well's operating WOB).

    Returns
    -------
    dict
        The summary (as written to ``summary.json``).
    """
    from .well import _well
    w = _well(well)                  # a malformed file is refused first
    s = _settings(w, bit_torque, friction_factors, element_length, wob)
    try:
        from bondgraph_components.wells.torque_drag import (OPERATIONS, drag_chart,
                                                            torque_and_drag)
    except ImportError as exc:
        from bondgraph.exceptions import MissingDependencyError
        raise MissingDependencyError(f"torque-drag: the soft-string model "
                                     f"(bondgraph_components.wells.torque_drag) is not in "
                                     f"this installation ({exc})") from None
    traj, layout, hole = w.trajectory(), w.layout(), w.hole_sections()
    results = {}
    for op in OPERATIONS:
        on_bottom = op in ("rotate_on_bottom", "slide")
        results[op] = torque_and_drag(traj, layout, hole, op,
                                      wob=s["wob"] if on_bottom else 0.0,
                                      bit_torque=s["bit_torque"] if on_bottom else 0.0,
                                      element_length=s["element_length"])
    chart = drag_chart(traj, layout, hole, s["friction_factors"],
                       element_length=s["element_length"])
    reports, flags = _buckling(results)
    summary = dict(
        case="torque-drag", well=w.describe(), settings=dict(s),
        operations={op: _plain(r.summary()) for op, r in results.items()},
        drag_chart=dict(friction_factors=list(map(float, chart.friction_factors)),
                        depths=chart.depths.tolist(), free_weight=chart.free_weight.tolist(),
                        hook_load={op: v.tolist() for op, v in chart.hook_load.items()},
                        surface_torque={op: v.tolist()
                                        for op, v in chart.surface_torque.items()}),
        buckling=flags,
        figures={"drag_chart.png": "hook load against bit depth for each friction factor",
                 "profiles.png": "axial force, torque and side force along the string, "
                                 "with the buckling limits of drilling on bottom"},
        tables={"profiles.csv": "axial force [kN] and torque [kN m] at the nodes",
                "drag_chart.csv": "hook load [kN] by bit depth and friction factor"},
        out_dir=out_dir, units=dict(UNITS))
    figures = _figures(w, results, chart, reports["rotate_on_bottom"])  # before writing
    _write(out_dir, summary, results, chart, figures)
    return summary


def _buckling(results):
    """Buckling flags (sinusoidal, helical) by section and depth, per operation
    (:func:`bondgraph_components.wells.buckling.buckling_check`), and the reports."""
    from bondgraph_components.wells.buckling import buckling_check
    reports = {op: buckling_check(r) for op, r in results.items()}
    return reports, {op: dict(buckled=rep.buckled, intervals=_plain(rep.summary()))
                     for op, rep in reports.items()}


def _plain(v):
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return v


def _figures(w, results, chart, buckling):
    from bondgraph_components.wells.plots import plot_drag_chart, plot_profiles
    return {"drag_chart.png": plot_drag_chart(chart, None, title=f"{w.name}: drag chart"),
            "profiles.png": plot_profiles(list(results.values()), None, buckling=buckling,
                                          title=f"{w.name}: soft-string torque and drag "
                                                f"(buckling limits: drilling)")}


def _write(out_dir, summary, results, chart, figures):
    from bondgraph.plotting import save_figure
    from bondgraph.results import atomic_write
    os.makedirs(out_dir, exist_ok=True)
    with atomic_write(os.path.join(out_dir, "summary.json")) as fh:
        json.dump(summary, fh, indent=2, allow_nan=False)
        fh.write("\n")
    ops = list(results)
    first = results[ops[0]]
    with atomic_write(os.path.join(out_dir, "profiles.csv")) as fh:
        fh.write(",".join(["md"] + [f"axial_force_{op}" for op in ops]
                          + [f"torque_{op}" for op in ops]) + "\n")
        fh.write(",".join(["m"] + ["kN"] * len(ops) + ["kN m"] * len(ops)) + "\n")
        for j, md in enumerate(first.md):
            fh.write(",".join(f"{v:.8g}" for v in [md]
                              + [results[op].axial_force[j] / 1e3 for op in ops]
                              + [results[op].torque[j] / 1e3 for op in ops]) + "\n")
    with atomic_write(os.path.join(out_dir, "drag_chart.csv")) as fh:
        cols = [(op, i) for op in chart.operations for i in range(len(chart.friction_factors))]
        fh.write(",".join(["depth", "free_weight"] + [
            f"{op}_mu{chart.friction_factors[i]:g}" for op, i in cols]) + "\n")
        fh.write(",".join(["m", "kN"] + ["kN"] * len(cols)) + "\n")
        for j, d in enumerate(chart.depths):
            fh.write(",".join(f"{v:.8g}" for v in [d, chart.free_weight[j] / 1e3] + [
                chart.hook_load[op][i, j] / 1e3 for op, i in cols]) + "\n")
    for name, fig in figures.items():
        save_figure(fig, os.path.join(out_dir, name), dpi=110)


def format_summary(s: dict) -> str:
    """The lines ``bondgraph torque-drag`` prints.

    Parameters
    ----------
    s : dict
        A summary of :func:`torque_drag`.

    Returns
    -------
    str
    """
    w = s["well"]
    lines = [f"Torque and drag of '{w['name']}' ({w['md']:.0f} m MD, string "
             f"{w['string_length']:.1f} m; WOB {s['settings']['wob'] / 1e3:.1f} kN, bit torque "
             f"{s['settings']['bit_torque'] / 1e3:.2f} kN m on bottom):"]
    for op, r in s["operations"].items():
        neutral = r.get("neutral_point")
        lines.append(f"  {op:<18} hook load {r['hook_load'] / 1e3:8.1f} kN, surface torque "
                     f"{r['surface_torque'] / 1e3:6.2f} kN m, max side force "
                     f"{r['max_side_force']:7.0f} N/m at {r['max_side_force_md']:.0f} m"
                     + (f", neutral point {neutral:.0f} m" if neutral is not None else ""))
    flagged = [f"{op}: {iv['state']} {iv['top_md']:.0f}-{iv['bottom_md']:.0f} m "
               f"({iv['string_section']})" for op, b in s["buckling"].items()
               for iv in b["intervals"]]
    lines.append("  buckling: " + ("; ".join(flagged) if flagged else "none flagged"))
    lines.append(f"  summary.json, profiles.csv, drag_chart.csv and figures in {s['out_dir']}/")
    return "\n".join(lines)


def _quantity(kind):
    def parse(text):
        import argparse

        from bondgraph_components.wells.units import UnitProblem, to_internal
        try:
            return to_internal(text, kind)
        except UnitProblem as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    parse.__name__ = kind
    return parse


def _numbers(text):
    import argparse
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}; expected friction factors such as "
                                         f"0.1,0.2,0.3") from None
    if not values:
        raise argparse.ArgumentTypeError(f"{text!r}; expected at least one friction factor")
    return values


def add_parser(subparsers: argparse._SubParsersAction,
               parents: list[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    """Add ``bondgraph torque-drag`` to the command line (the drilling case's
    ``COMMANDS``).

    Parameters
    ----------
    subparsers : argparse sub-parsers action
        The command line's.
    parents : list of argparse.ArgumentParser
        The common options.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = subparsers.add_parser(
        "torque-drag", parents=parents, help="soft-string torque and drag of a well file",
        description="Soft-string torque and drag of a well file (docs/wellfile.md): hook load, "
                    "surface torque and side forces for tripping in and out, rotating off "
                    "and on bottom and sliding, and the drag chart; writes summary.json, "
                    "profiles.csv, drag_chart.csv and figures.")
    p.add_argument("well", metavar="WELL", help="a well file (YAML)")
    p.add_argument("--out", metavar="DIR", help="output directory (default "
                                                "out/torque-drag/<the well file's name>)")
    p.add_argument("--bit-torque", type=_quantity("torque"), metavar="TORQUE",
                   help="torque at the bit on bottom, e.g. '10 kN*m' (plain: N m)")
    p.add_argument("--wob", type=_quantity("force"), metavar="FORCE",
                   help="weight on bit on bottom, e.g. '15 klbf' (default the well's)")
    p.add_argument("--friction-factors", type=_numbers, metavar="MU,...",
                   help="the drag chart's friction factors (default 0.1,0.2,0.3,0.4)")
    p.add_argument("--element-length", type=_quantity("length"), metavar="LENGTH",
                   help="element length, e.g. '1 m' (default 1 m)")
    p.set_defaults(func=_command)
    return p


def _command(args):
    out = args.out or os.path.join("out", "torque-drag",
                                   os.path.splitext(os.path.basename(args.well))[0])
    s = torque_drag(args.well, out, bit_torque=args.bit_torque,
                    friction_factors=args.friction_factors,
                    element_length=args.element_length, wob=args.wob)
    sys.stdout.write(format_summary(s) + "\n")
    return 0
