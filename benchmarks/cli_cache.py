"""Benchmark: the command line on Case 1, first call (cold cache) and second call.

Runs ``bondgraph check case1``, ``equations case1``, ``draw case1 --expand -o
.svg`` and ``draw case1 -o .png`` as separate processes, in a fresh cache
directory (first call: builds) and again (second call: from the cache), and
prints the wall time and the CPU time (user + system, which a busy machine
inflates less) of each whole process, imports included, and the ratio
second / first.

Run: ``PYTHONPATH=. python benchmarks/cli_cache.py [--repeat R]``
"""

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMMANDS = [["check", "case1"], ["equations", "case1"],
            ["draw", "case1", "--expand", "-o", "{tmp}/case1.svg"],
            ["draw", "case1", "-o", "{tmp}/case1.png"]]


def _run(argv, env):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "bondgraph", *argv], cwd=ROOT, env=env, check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="second calls (best is shown)")
    args = ap.parse_args(argv)
    print(f"{'command':<34} {'first wall/cpu [s]':>19} {'second wall/cpu [s]':>20} "
          f"{'second/first':>12}")
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, BONDGRAPH_CACHE_DIR=os.path.join(tmp, "cache"),
                   PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
                   MPLBACKEND="Agg")
        for command in COMMANDS:
            argv_ = [a.format(tmp=tmp) for a in command]
            first = _run(argv_, env)
            second = min((_run(argv_, env) for _ in range(args.repeat)), key=lambda r: r[0])
            name = " ".join(command).replace("{tmp}/", "")
            print(f"{name:<34} {first[0]:9.2f} / {first[1]:5.2f}   {second[0]:9.2f} / "
                  f"{second[1]:5.2f}   {second[0] / first[0]:12.2f}")


if __name__ == "__main__":
    main()
