"""Campbell diagram of a drill string: whirl frequencies and damping ratios
against rotary speed in the stationary frame, from the exact linearisation
about steady rotation (a relative equilibrium) at each speed, with the
critical speeds (where a forward or backward whirl frequency meets the spin).

    python examples/drillstring_campbell.py [--case drilling|case1] [--out DIR]
        [--min-speed W] [--max-speed W] [--speeds N] [--frame stationary|rotating]
        [--set NAME=VALUE ...]

``--case drilling`` (the default) is any layout of :mod:`bondgraph_models.drilling`
(``--set`` its options, e.g. ``--set sections='paper' --set wob=2000``): steady
drilling with the bit sliding on the rock, the lateral modes stiffened by the
equilibrium's tension. ``--case case1`` is the paper's Case 1 string (no
tension stiffening: its lateral critical speeds are below 1e-3 rad/s).

Writes ``campbell.csv`` (one row per speed and mode), ``critical_speeds.csv``
and ``campbell.png``; prints the critical speeds.
"""

import argparse
import ast
import os
import sys
import time

import numpy as np

from bondgraph_models.campbell import campbell, drilling_campbell


def _options(pairs, parser):
    options = {}
    for item in pairs:
        name, sep, value = item.partition("=")
        if not sep or not name:
            parser.error(f"--set {item!r}: expected NAME=VALUE")
        try:
            options[name] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            options[name] = value
    return options


def main(argv=None):
    parser = argparse.ArgumentParser(
        description=" ".join(__doc__.split("\n\n")[0].split()))
    parser.add_argument("--case", choices=("drilling", "case1"), default="drilling")
    parser.add_argument("--out", default=os.path.join("out", "campbell"))
    parser.add_argument("--min-speed", type=float, default=None,
                        help="rad/s (default 0.01 for drilling, above the bit's stick band; 0 "
                             "for case1)")
    parser.add_argument("--max-speed", type=float, default=None,
                        help="rad/s (default 0.5 for drilling, 20 for case1)")
    parser.add_argument("--speeds", type=int, default=26, help="number of speeds (default 26)")
    parser.add_argument("--frame", choices=("stationary", "rotating"), default="stationary")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a drilling option (repeatable)")
    args = parser.parse_args(argv)
    drilling = args.case == "drilling"
    lo = args.min_speed if args.min_speed is not None else (0.01 if drilling else 0.0)
    hi = args.max_speed if args.max_speed is not None else (0.5 if drilling else 20.0)
    if args.speeds < 2 or not hi > lo >= 0:
        parser.error("expected --speeds >= 2 and --max-speed > --min-speed >= 0")
    options = _options(args.set, parser)
    if options and not drilling:
        parser.error("--set takes drilling options; --case case1 has none")
    os.makedirs(args.out, exist_ok=True)
    speeds = np.linspace(lo, hi, args.speeds)
    t0 = time.perf_counter()
    if drilling:
        cd = drilling_campbell(speeds, frame=args.frame, **options)
        name = "drilling string" + (f" ({', '.join(args.set)})" if args.set else
                                    " (the default well)")
    else:
        cd = campbell(speeds, frame=args.frame)
        name = "Case 1 string"
    elapsed = time.perf_counter() - t0
    print(f"Campbell diagram of the {name}, {speeds.size} speeds from {lo:g} to {hi:g} rad/s "
          f"in {elapsed:.1f} s ({cd.frame} frame)")
    print(f"critical speeds (whirl frequency = spin), {len(cd.critical_speeds)}:")
    print(f"{'whirl':>9} {'mode':>5} {'rad/s':>12} {'rpm':>10}")
    for c in cd.critical_speeds:
        print(f"{c.whirl:>9} {c.mode:5d} {c.speed:12.6g} {c.rpm:10.4g}")
    csv = cd.to_csv(os.path.join(args.out, "campbell.csv"))
    cd.critical_speeds_to_csv(os.path.join(args.out, "critical_speeds.csv"))
    png = os.path.join(args.out, "campbell.png")
    # The whirl curves near the spin line: up to 2.5 times the top speed.
    cd.plot(png, title=f"{name}: Campbell diagram",
            max_frequency=2.5 * hi if drilling else max(60.0, 3 * hi))
    print(f"figures and tables in {args.out} ({os.path.basename(csv)}, critical_speeds.csv, "
          f"campbell.png)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
