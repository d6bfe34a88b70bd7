"""``bondgraph sweep``: a parameter study from the command line.

::

    bondgraph sweep MODEL --grid NAME=START:STOP:COUNT ... [--samples N --seed S
                    --sample NAME=KIND:ARGS ...] [--points FILE.csv]
                    [--metric SPEC ...] [--keep NAME ...] [--set NAME=VALUE ...]
                    --out DIR [--scheduler ADDRESS | --jobs N] [--resume]
                    [--level METRIC=VALUE ...] [--label NAME=TEXT ...]
                    [--no-batch] [--progress]

``--grid`` makes a full grid (``NAME=V1,V2,...`` lists values), ``--samples``
draws Monte Carlo points from the ``--sample`` distributions (with ``--grid``,
at every grid point), ``--points`` reads a CSV table of points (header: the
names). ``--set`` fixes run settings (``t_end``, ``points``, ``method``,
``rtol``, ``atol``, ``max_step``, ``first_step``), parameter, state or input
values, or build options, as for ``bondgraph run``. After the study, a map
(two grid names), a curve (one) or a histogram (samples) of each metric is
written next to the data, with the contour / threshold of ``--level``; the
axes carry the labels and units the model declares (``VARIABLES``,
:mod:`bondgraph.metadata`), or ``--label NAME=TEXT``.

Bad designs exit with status 2 before any point runs, naming the entry.
"""

import os
import sys

__all__ = ["add_parser", "run"]


def add_parser(sub, parents):
    """Register the ``sweep`` subcommand on an argparse subparsers object."""
    s = sub.add_parser(
        "sweep", parents=parents, help="run a parameter study (grid or Monte Carlo)",
        description="Run MODEL at every point of a grid and/or random samples of "
                    "parameters, initial states, inputs or build options; keep named "
                    "metrics per point; write a resumable journal and the dataset "
                    "(results.npz, results.csv) and plots to --out.")
    s.add_argument("model", metavar="MODEL",
                   help="a registered case, module:function factory or model file")
    s.add_argument("--grid", action="append", default=[], metavar="NAME=START:STOP:COUNT",
                   help="a grid axis (or NAME=V1,V2,...); may repeat")
    s.add_argument("--samples", type=int, metavar="N", help="number of random samples")
    s.add_argument("--seed", type=int, default=0, metavar="S", help="seed (default 0)")
    s.add_argument("--sample", action="append", default=[], metavar="NAME=KIND:ARGS",
                   help="a sampled name, e.g. mu=uniform:0.3:0.5, k=normal:1:0.1 "
                        "(uniform, normal, lognormal, loguniform, triangular); may repeat")
    s.add_argument("--lhs", action="store_true", help="Latin hypercube samples")
    s.add_argument("--points", dest="points_file", metavar="FILE.csv",
                   help="a CSV table of points (header row: the swept names)")
    s.add_argument("--metric", action="append", default=[], metavar="SPEC",
                   help="[NAME=]KIND:QUANTITY (final, max, min, absmax, ptp, mean, rms), "
                        "[NAME=]module:function, or a function of the model's module; "
                        "may repeat")
    s.add_argument("--keep", action="append", default=[], metavar="NAME",
                   help="keep the trajectory of this state or output; may repeat")
    s.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="a run setting, parameter/state/input value or build option; "
                        "may repeat")
    s.add_argument("--out", required=True, metavar="DIR", help="the study's directory")
    s.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on the Dask cluster at ADDRESS (e.g. tcp://host:8786)")
    s.add_argument("--jobs", type=int, metavar="N",
                   help="local worker processes (default: one per core; 1: this process)")
    s.add_argument("--resume", action="store_true",
                   help="continue the study in --out; finished points are not rerun")
    s.add_argument("--level", action="append", default=[], metavar="METRIC=VALUE",
                   help="threshold of a metric: contour on maps, exceedance on histograms")
    s.add_argument("--label", action="append", default=[], metavar="NAME=TEXT",
                   help="axis label of a swept name or metric in the plots, e.g. "
                        "'R_damper=damping [N s/m]' (default: the model's own, with units); "
                        "may repeat")
    s.add_argument("--max-points", type=int, default=None, metavar="N",
                   help="refuse a design of more than N points (default 1000000)")
    s.add_argument("--no-batch", action="store_true",
                   help="integrate point by point (not in the batched C loop)")
    s.add_argument("--no-plots", action="store_true", help="write no figures")
    s.add_argument("--progress", action="store_true", default=None,
                   help="show a progress bar even off a terminal")
    s.set_defaults(func=run)
    return s


def _usage(exc):
    from ..resolve import UsageError
    return UsageError(str(exc))


def _count_rows(path, limit):
    """Data rows of the CSV file at ``path``, counted without holding it; stops
    (returning ``limit + 1``) once there are more than ``limit``."""
    rows, tail = -1, b"\n"
    with open(path, "rb") as fh:
        while True:
            block = fh.read(1 << 20)
            if not block:
                break
            rows += block.count(b"\n")
            tail = block[-1:]
            if rows > limit:
                return limit + 1
    return rows + (tail != b"\n")


def _design(args):
    from ..exceptions import DesignError
    from ..sweep.design import (MAX_POINTS, Grid, Points, Samples, parse_distribution,
                                parse_range)
    limit = MAX_POINTS if args.max_points is None else args.max_points
    if limit < 1:
        raise DesignError(f"--max-points {limit}: expected N >= 1")
    parts = []
    if args.grid:
        axes = {}
        for item in args.grid:
            name, values = parse_range(item, limit)
            if name in axes:
                raise DesignError(f"--grid {item!r}: '{name}' is given twice")
            axes[name] = values
        parts.append(Grid(axes))
    if args.samples is not None or args.sample:
        if args.samples is None:
            raise DesignError("--sample given without --samples N")
        if args.samples < 1:
            raise DesignError(f"--samples {args.samples}: expected N >= 1")
        if not args.sample:
            raise DesignError("--samples given without any --sample NAME=KIND:ARGS")
        dists = {}
        for item in args.sample:
            name, dist = parse_distribution(item)
            if name in dists:
                raise DesignError(f"--sample {item!r}: '{name}' is given twice")
            dists[name] = dist
        parts.append(Samples(dists, args.samples, seed=args.seed,
                             method="lhs" if args.lhs else "random"))
    if args.points_file:
        from ..results import read_csv
        try:
            rows = _count_rows(args.points_file, limit)
        except OSError as exc:
            raise DesignError(f"--points {args.points_file}: cannot read it: {exc}") from None
        if rows > limit:
            raise DesignError(f"--points {args.points_file}: more than --max-points "
                              f"{limit} rows; give a smaller table or raise --max-points")
        try:
            cols = read_csv(args.points_file)
        except Exception as exc:
            raise DesignError(f"--points {args.points_file}: {exc}") from None
        parts.append(Points(cols))
    if not parts:
        raise DesignError("no design: give --grid, --samples with --sample, or --points")
    design = parts[0]
    for p in parts[1:]:
        design = design * p
    return design


def _label_options(items):
    from ..exceptions import DesignError
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip() or not text.strip():
            raise DesignError(f"--label {item!r}: expected NAME=TEXT")
        if name.strip() in out:
            raise DesignError(f"--label {item!r}: '{name.strip()}' is given twice")
        out[name.strip()] = text.strip()
    return out


def _levels(items):
    from ..exceptions import DesignError
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise DesignError(f"--level {item!r}: expected METRIC=VALUE") from None
        if not sep or not name.strip():
            raise DesignError(f"--level {item!r}: expected METRIC=VALUE")
    return out


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the driver so that the study ends as on Ctrl-C
    (workers ended, journal closed), then exits with status 143."""


def _on_sigterm(signum, frame):
    raise Terminated()


def run(args):
    """Run the subcommand; returns the exit status (130 on Ctrl-C, 143 on
    SIGTERM, with the finished points in the journal for --resume)."""
    import signal
    import threading
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if main_thread else None
    try:
        return _run(args)
    except Terminated:
        print(f"bondgraph sweep: terminated: the finished points are in {args.out}; run "
              f"the same command with --resume to go on", file=sys.stderr)
        return 143
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _run(args):
    from ..resolve import parse_settings
    from ..exceptions import DesignError
    from ..progress import build_stages, require_tqdm
    from ..sweep.study import split_settings, sweep
    require_tqdm(args.progress)          # before the model is built or --out made
    settings = parse_settings(args.set)
    try:
        design = _design(args)
        levels = _levels(args.level)
        labels = _label_options(args.label)
        # A cold build of the model (here, or in sweep(): the driver builds
        # every option combination before any point runs) reports its stages.
        with build_stages(f"bondgraph sweep {args.model}", args.progress):
            split = split_settings(args.model, settings)
            if not args.metric and not args.keep:
                raise DesignError("no --metric (or --keep) given; e.g. --metric final:NAME")
            executor = args.scheduler
            if executor is not None and args.jobs is not None:
                raise DesignError("--scheduler and --jobs exclude each other")
            result = sweep(args.model, design, metrics=args.metric, keep=args.keep,
                           executor=executor, jobs=args.jobs, out=args.out,
                           resume=args.resume, batch=False if args.no_batch else "auto",
                           progress=args.progress, max_points=args.max_points,
                           labels=labels, **split)
    except DesignError as exc:
        raise _usage(exc) from None
    except Terminated:
        raise
    except KeyboardInterrupt:
        print(f"interrupted: the finished points are in {args.out}; run the same command "
              f"with --resume to go on", file=sys.stderr)
        raise
    unknown = sorted(set(levels) - set(result.metrics))
    if unknown:
        print(f"note: --level for {unknown}, which are not metrics of this study",
              file=sys.stderr)
    st = result.stats
    n = result.design.size
    rate = st["computed"] / st["seconds"] if st.get("seconds") else float("nan")
    print(f"sweep of {args.model}: {n} points ({' x '.join(map(str, result.design.shape))}"
          f" over {', '.join(result.design.names)}); ran {st['computed']} "
          f"({st['resumed']} finished before) in {st['seconds']:.2f} s "
          f"({rate:.1f} simulations/s, {st.get('executor')}, {'+'.join(st['paths']) or '-'})")
    print(f"failed: {result.n_failed}")
    for i, msg in list(result.errors.items())[:5]:
        print(f"  point {i} {result.design.point(i)}: {msg}")
    _summaries(result, levels)
    print(f"wrote {os.path.join(args.out, 'results.npz')}")
    print(f"wrote {os.path.join(args.out, 'results.csv')}")
    if not args.no_plots:
        for path in _figures(result, args.out, levels):
            print(f"wrote {path}")
    return 0


def _summaries(result, levels):
    import numpy as np
    ok = np.asarray(result.ok)
    for name, values in result.metrics.items():
        v = np.asarray(values)[ok]
        if not v.size:
            continue
        line = (f"  {name}: min {v.min():.6g}, mean {v.mean():.6g}, max {v.max():.6g}")
        if name in levels:
            # Imported here: plots imports matplotlib (1 s), which --no-plots
            # without --level need not pay.
            from ..sweep.plots import exceedance
            p, lo, hi = exceedance(result, name, levels[name])
            line += f"; P(> {levels[name]:g}) = {p:.4f} (95 % interval {lo:.4f} .. {hi:.4f})"
        print(line)


def _figures(result, out, levels):
    from ..sweep.plots import plot_curve, plot_histogram, plot_map
    d = result.design
    grid = [n for n in d.dims if n in d.coords]
    sampled = any(dim in ("sample", "point") for dim in d.dims)
    paths = []
    for name in result.metrics:
        level = levels.get(name)
        safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
        if len(grid) >= 2:
            paths.append(os.path.join(out, f"map_{safe}.png"))
            plot_map(result, name, grid[0], grid[1], level=level, path=paths[-1])
        elif len(grid) == 1:
            paths.append(os.path.join(out, f"curve_{safe}.png"))
            plot_curve(result, name, grid[0], level=level, path=paths[-1])
        if sampled:
            paths.append(os.path.join(out, f"hist_{safe}.png"))
            plot_histogram(result, name, level=level, path=paths[-1])
    return paths
