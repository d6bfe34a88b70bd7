"""Shared by the FMI 2.0 and 3.0 tests: run an FMU with FMPy, compare it with
the native run."""

import numpy as np

#: Relative tolerance of both runs.
TIGHT = 1e-10


def run_fmu(path, kind, t_end, names, start_values=None, dt=None):
    import fmpy
    dt = dt or t_end / 50
    return fmpy.simulate_fmu(path, fmi_type=kind, stop_time=t_end, output_interval=dt,
                             relative_tolerance=TIGHT, output=list(names),
                             start_values=start_values or {})


def assert_agree(res, r, names, rel=1e-6):
    for n in names:
        ref = res[n]
        scale = max(np.max(np.abs(ref)), 1e-300)
        err = np.max(np.abs(r[n] - ref)) / scale
        assert err < rel, f"{n}: relative difference {err:.2e}"


def agree_with_native(path, kind, model, t_end, names, params=None, dt=None):
    """Run the FMU and ``simulate(model)`` with the same parameters, assert
    that ``names`` agree to 1e-6 relative, return FMPy's result."""
    from bondgraph import simulate
    params = params or {}
    r = run_fmu(path, kind, t_end, names, start_values=params, dt=dt)
    res = simulate(model, (0.0, t_end), t_eval=r["time"], params=params, rtol=TIGHT,
                   atol=1e-12)
    assert_agree(res, r, names)
    return r
