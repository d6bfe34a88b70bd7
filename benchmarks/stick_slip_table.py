"""The stick-slip table of note D7 (docs/physics.md): each top-drive controller
started from rest in the default drilling well, over 30-100 rpm.

What ``bondgraph run drilling --set rpm=R --set controller=C --set t_end=150``
does, for each controller C and set-point R: the static drilling equilibrium
(the bit stuck under its weight on bit), 150 s of the switching model, and
the bit-speed statistics over the whole cycles of the last 75 s (the settled
window). Beside the three named controllers, SoftTorque and impedance
matching tuned for the stability margin over 35-100 rpm
(:func:`bondgraph_models.tuning.tune_for_margin`). For each controller it
also finds, by bisection to 0.25 rpm, the lowest set-point from which a
600 s start from rest settles (severity < 0.3 over the last 300 s, the range
not growing), and the linear onset (the rightmost
torsional eigenvalue crossing the imaginary axis,
:func:`bondgraph_models.stick_slip.linear_onset`).

    python benchmarks/stick_slip_table.py [--full] [--json FILE]

``--full`` runs the model with its four lateral modes each way, as the
command line does (each controller's first build takes about 15 s); by
default they are left out (``n_x = n_y = 0``): in the centred vertical string
torsion does not couple to them, and the numbers agree (checked at 40 rpm by
tests/models/test_controllers.py, slow).
"""

import argparse
import json
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from bondgraph import simulate  # noqa: E402
from bondgraph_models import drilling, stick_slip  # noqa: E402
from bondgraph_models.tuning import tune_for_margin  # noqa: E402

RPMS = (30, 35, 40, 45, 50, 60, 70, 80, 90, 100)
SETTLED = 0.3


def from_rest(model, rpm, t_end=150.0):
    """Bit-speed statistics of a start from rest at ``rpm`` (last half), and
    whether the bit speed's range still grows (the last quarter's against the
    third's: an oscillation of unstable steady drilling that has not yet grown
    to stick-slip in the run)."""
    case, eqs, num = model
    params = drilling.parameters(case, rpm=rpm)
    x0 = drilling.initial_state(case, eqs, num, params)
    te = np.linspace(0.0, t_end, int(t_end * 50) + 1)
    res = simulate(num, (0.0, t_end), x0=x0, params=params, t_eval=te, rtol=1e-6, atol=1e-8)
    w = res["f_string.bit_friction"]
    stats = drilling.bit_speed_statistics(res.t, w)
    stats["breakaway_time"] = drilling.breakaway_time(res.t, w)
    q3, q4 = np.ptp(w[(te >= 0.5 * t_end) & (te < 0.75 * t_end)]), np.ptp(w[te >= 0.75 * t_end])
    stats["growing"] = bool(q4 > 1.01 * q3 and q4 > 1e-3 * rpm * np.pi / 30)
    return stats


def settles(model, rpm, t_end=600.0):
    # Longer than the table's runs: a controller with a small integral gain
    # settles slowly, and an unstable steady state can take minutes to grow.
    s = from_rest(model, rpm, t_end)
    return (s["breakaway_time"] is not None and s["stick_slip_severity"] < SETTLED
            and not s["growing"])


def boundary(model, lo=20.0, hi=100.0, tol=0.25):
    """The lowest set-point [rpm] from which the start settles (bisection,
    assuming it settles above and not below); None if not at ``hi``."""
    if not settles(model, hi):
        return None
    if settles(model, lo):
        return lo
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if settles(model, mid):
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def onset(model, lo=15.0, hi=60.0):
    case, eqs, num = model
    try:
        return stick_slip.linear_onset(case, eqs, num, lo, hi, tol=0.1)
    except Exception:                        # no crossing in the bracket: say so
        return None


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="with the lateral modes")
    parser.add_argument("--json", default=None, help="write the numbers to this file")
    args = parser.parse_args(argv)
    lateral = {} if args.full else dict(n_x=0, n_y=0)
    t0 = time.perf_counter()
    tuned = {k: tune_for_margin(k, (35.0, 100.0), 4) for k in ("softtorque", "impedance")}
    controllers = {
        "stiff PI": "pi",
        "SoftTorque": "softtorque",
        "SoftTorque, tuned": tuned["softtorque"].controller,
        "impedance matching": "impedance",
        "impedance, tuned": tuned["impedance"].controller,
    }
    for k, r in tuned.items():
        print(f"tuned {k}: {r.gains}, margin {r.margin:.4f} (rule {r.default_margin:.4f}) "
              f"at {r.rpm:g} rpm, {r.evaluations} evaluations", flush=True)
    table, bounds = {}, {}
    for label, c in controllers.items():
        model = drilling.load(controller=c if isinstance(c, str) else c, **lateral)
        row = {}
        for rpm in RPMS:
            row[rpm] = from_rest(model, float(rpm))
        table[label] = row
        bounds[label] = dict(settles_from=boundary(model), linear_onset=onset(model))
        print(f"{label}: settles from rest above {bounds[label]['settles_from']} rpm, "
              f"linear onset {bounds[label]['linear_onset']} rpm", flush=True)
    print("\n| rpm | " + " | ".join(controllers) + " |")
    print("|---|" + "---|" * len(controllers))
    for rpm in RPMS:
        cells = []
        for label in controllers:
            s = table[label][rpm]
            if s["breakaway_time"] is None:
                cells.append("never free")
            else:
                cells.append(f"{s['stick_slip_severity']:.2g}{' growing' if s['growing'] else ''}"
                             f" ({s['breakaway_time']:.0f} s)")
        print(f"| {rpm} | " + " | ".join(cells) + " |")
    print(f"\n{time.perf_counter() - t0:.0f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(table={k: {str(r): v for r, v in row.items()}
                                  for k, row in table.items()},
                           bounds=bounds,
                           tuned={k: dict(gains=r.gains, margin=r.margin,
                                          default_margin=r.default_margin)
                                  for k, r in tuned.items()}), fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
