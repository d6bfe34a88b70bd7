"""Benchmark: one compiled object of the integration loops for every model,
this tree against an earlier revision, side by side in one run.

Each tree runs, in a fresh process with an empty model cache: the cold build
of a first model (the mass-spring-damper, the loops compiled with it), the
cold builds of five more small models (different sizes: a chain of 2..6
masses; here the loops are linked, not compiled), the CPU time of those five
builds, and the C RK45 loop's wall time per simulated second on the
mass-spring-damper (n = 2, the loops' own overhead dominates) and on Case 1
(n = 36) once built. The trees run in turn (A B A B ...); the ratios are
taken pair by pair and their medians printed.

Run::

    python3 benchmarks/loops_object.py --baseline 9abd8e5 --runs 3
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent

CODE = r"""
import json, resource, time
from bondgraph import BondGraph, C, I, One, R, Se, Zero, derive_equations
from bondgraph.numeric import numeric_model
from bondgraph.simulate import simulate

def chain(n):
    g = BondGraph(f"chain{n}")
    g.add(Se("F", 1.0))
    for k in range(n):
        g.add(One(f"v{k}"), I(f"m{k}", 1.0 + k), R(f"r{k}", 0.3))
        g.connect(f"v{k}", f"m{k}"); g.connect(f"v{k}", f"r{k}")
        if k:
            g.add(Zero(f"f{k}"), C(f"k{k}", 0.5))
            g.connect(f"v{k-1}", f"f{k}"); g.connect(f"f{k}", f"v{k}"); g.connect(f"f{k}", f"k{k}")
        else:
            g.add(C("k0", 0.5)); g.connect("v0", "k0")
    g.connect("F", "v0")
    return derive_equations(g)

def cpu():
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime

out = {}
first = numeric_model(chain(1), backend="compiled")
eqs = [chain(n) for n in range(2, 7)]
c0 = cpu()
models = [numeric_model(e, backend="compiled") for e in eqs]
out["five_builds_cpu"] = cpu() - c0

def t_rt(num, t_end, **kw):
    best = 1e9
    for _ in range(3):
        t0 = time.perf_counter()
        simulate(num, (0.0, t_end), method="RK45", solver="c", **kw)
        best = min(best, time.perf_counter() - t0)
    return best / t_end

out["msd_t_rt"] = t_rt(first, 2000.0, max_step=1e-3)
try:
    from bondgraph_models.drillstring import load
except ImportError:
    from models.drillstring import load
case, eqs, num = load(backend="compiled")
out["case1_t_rt"] = t_rt(num, 2.0, inputs=case.drive.inputs())
print(json.dumps(out))
"""


def run(tree, cache):
    env = dict(os.environ, PYTHONPATH=str(tree / ".shim") + os.pathsep + str(tree),
               BONDGRAPH_CACHE_DIR=cache, BONDGRAPH_CACHE_KEY=cache + ".key")
    proc = subprocess.run([sys.executable, "-c", CODE], env=env, capture_output=True,
                          text=True, cwd=tree)
    if proc.returncode:
        raise SystemExit(f"{tree}: {proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def shim(tree):
    """Import names for a source tree (the folders install under other names)."""
    s = tree / ".shim"
    s.mkdir(exist_ok=True)
    for name, folder in (("bondgraph", "bondgraph"), ("bondgraph_components", "components"),
                         ("bondgraph_models", "models")):
        if not (s / name).exists() and (tree / folder).exists():
            (s / name).symlink_to(tree / folder)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", required=True, help="git revision to compare with")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "baseline"
        subprocess.run(["git", "-C", str(HERE), "worktree", "add", "-q", "--detach",
                        str(base), args.baseline], check=True)
        try:
            shim(base)
            shim(HERE)
            rows = []
            for k in range(args.runs):
                a = run(HERE, tempfile.mkdtemp(dir=tmp))
                b = run(base, tempfile.mkdtemp(dir=tmp))
                rows.append((a, b))
                print(f"run {k + 1}: this {a}\n       {args.baseline} {b}", flush=True)
        finally:
            subprocess.run(["git", "-C", str(HERE), "worktree", "remove", "--force",
                            str(base)], check=False)
    for name in rows[0][0]:
        ratio = statistics.median(a[name] / b[name] for a, b in rows)
        print(f"{name:18s} this / {args.baseline}: {ratio:.3f} "
              f"(this {statistics.median(a[name] for a, _ in rows):.4g}, "
              f"baseline {statistics.median(b[name] for _, b in rows):.4g})")


if __name__ == "__main__":
    main()
