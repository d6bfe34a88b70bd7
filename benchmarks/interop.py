"""Interoperability figures: exact linearisation of Case 1, FMU build times and
FMU-against-native agreement, Campbell diagram cost.

Printed side by side in one run:

* linearisation of the 18-DOF Case 1 string: building the exact derivative
  code (once per equations), one linearisation at a point, and against it
  one central finite-difference Jacobian of the compiled right-hand side
  (2n compiled calls), with the largest row-scaled difference between them;
* FMU export (generate C, compile, zip), FMI 2.0 and FMI 3.0, of the
  mass-spring-damper, the DC motor and Case 1, and the largest relative
  difference, over all states, of FMPy's run of each FMU (Co-Simulation and
  Model Exchange) against the library's own simulation (both at rtol 1e-10);
* the Campbell diagram: seconds per speed.

    PYTHONPATH=. python benchmarks/interop.py [--quick]
"""

import argparse
import os
import tempfile
import time

import numpy as np

from bondgraph import derive_equations, linearize, simulate


def case1_point(eqs):
    rng = np.random.default_rng(1)
    x = np.array([rng.uniform(-100, 100) if n.startswith("p_") else rng.uniform(-0.05, 0.05)
                  for n in eqs.state_names])
    names = eqs.state_names
    x[names.index("q_string.ds.theta")] = 0.3
    x[names.index("q_string.ds.qx1")] = 0.12      # some contact points through the wall
    return x


def linearisation(cache):
    from bondgraph.analysis.staged import staged_model
    from models.drillstring import load
    _, eqs, num = load(cache_root=cache)
    x = case1_point(eqs)
    t0 = time.perf_counter()
    staged_model(eqs, eqs.state_names)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    reps = 20
    for _ in range(reps):
        lin = linearize(eqs, x0=x)
    t_lin = (time.perf_counter() - t0) / reps
    p, u = num.parameter_vector(), np.zeros(0)
    t0 = time.perf_counter()
    J = np.empty_like(lin.A)
    for j in range(len(x)):
        h = 1e-6 * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        J[:, j] = (num.rhs(0.0, xp, u, p) - num.rhs(0.0, xm, u, p)) / (2 * h)
    t_fd = time.perf_counter() - t0
    err = np.max(np.abs(J - lin.A) / np.abs(lin.A).max(axis=1, keepdims=True))
    print("Linearisation of Case 1 (18 DOF, 40 states, wall contact engaged)")
    print(f"  exact derivative code, built once      {t_build:8.3f} s")
    print(f"  one exact linearisation at a point     {t_lin * 1e3:8.2f} ms")
    print(f"  central differences of the C rhs       {t_fd * 1e3:8.2f} ms   "
          f"(ratio exact / fd {t_lin / t_fd:.2f})")
    print(f"  max row-scaled |A_exact - A_fd|        {err:8.1e}")
    return eqs


def fmu_agreement(cache, quick):
    from bondgraph.export.fmu import export_fmu
    from models.demo import dc_motor, msd
    from models.drillstring import load
    _, eqs1, num1 = load(cache_root=cache)
    cases = [("mass-spring-damper", derive_equations(msd()), None, 10.0),
             ("DC motor", derive_equations(dc_motor()), None, 2.0),
             ("Case 1 drill string", eqs1, num1, 0.1 if quick else 0.5)]
    print("\nFMU export (ME + CS) and FMPy against the native run, rtol 1e-10")
    print(f"  {'model':<22}{'FMI':>5}{'build [s]':>10}{'CS max rel':>12}{'ME max rel':>12}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, eqs, num, t_end in cases:
            for version in ("2.0", "3.0"):
                path = os.path.join(tmp, f"m{version}.fmu")
                info = export_fmu(eqs, path, kind="both", fmi_version=version)
                errs = [_worst_difference(path, kind, eqs, num, t_end)
                        for kind in ("CoSimulation", "ModelExchange")]
                print(f"  {name:<22}{version:>5}{info.build_time:10.2f}{errs[0]:12.1e}"
                      f"{errs[1]:12.1e}")


def _worst_difference(path, kind, eqs, num, t_end):
    """Largest relative difference over the states of FMPy's run against ours."""
    import fmpy
    r = fmpy.simulate_fmu(path, fmi_type=kind, stop_time=t_end, output_interval=t_end / 50,
                          relative_tolerance=1e-10, output=list(eqs.state_names))
    res = simulate(num or eqs, (0.0, t_end), t_eval=r["time"], rtol=1e-10, atol=1e-12)
    worst = 0.0
    for s in eqs.state_names:
        scale = np.max(np.abs(res[s]))
        if scale > 1e-12:
            worst = max(worst, np.max(np.abs(r[s] - res[s])) / scale)
    return worst


def campbell_cost(eqs, quick):
    from models.campbell import campbell
    speeds = np.linspace(0.0, 20.0, 5 if quick else 21)
    campbell(speeds[:1], equations=eqs)          # derivative code already built
    t0 = time.perf_counter()
    cd = campbell(speeds, equations=eqs)
    dt = time.perf_counter() - t0
    print(f"\nCampbell diagram of Case 1: {speeds.size} speeds in {dt:.2f} s "
          f"({dt / speeds.size * 1e3:.0f} ms per speed); least damping ratio at 20 rad/s "
          f"{np.nanmin(cd.damping_ratio[-1]):.4f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bg-interop-bench-") as cache:
        eqs = linearisation(cache)
        fmu_agreement(cache, args.quick)
        campbell_cost(eqs, args.quick)


if __name__ == "__main__":
    main()
