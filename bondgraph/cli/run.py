"""``bondgraph run``: a registered case's run(), or a graph simulated with its
defaults (``states.csv``, ``states.png``)."""

from __future__ import annotations

import os

from ..cases import feature
from ..resolve import (UsageError, call_with_options, case_module, did_you_mean, is_file_spec,
                       known_options, parse_settings, resolve_model)
from ..checks import is_finite_number, is_integer

def _cmd_run(args):
    settings = parse_settings(args.set)
    spec = args.case
    if ":" in spec or is_file_spec(spec):
        return _run_graph(spec, settings, args.out)
    module = case_module(spec)
    t_end = settings.pop("t_end", None)
    kwargs = dict(settings)
    for dest in getattr(args, "case_arguments", ()):
        # The case's own arguments (RUN_ARGUMENTS), when given.
        if getattr(args, dest, None) is not None:
            if dest in kwargs:
                raise UsageError(f"--{dest.replace('_', '-')} and --set {dest}= both given; "
                                 f"expected one")
            kwargs[dest] = getattr(args, dest)
    if t_end is not None:
        kwargs["t_end"] = _t_end(t_end)
    known = known_options(module.run) | known_options(module.build) | {"t_end"}
    default_out = feature(module, "default_out")
    out = args.out or (default_out(**kwargs) if default_out else None) \
        or os.path.join("out", spec)
    from ..progress import build_stages
    with build_stages(f"bondgraph run {spec}", getattr(args, "progress", None)):
        summary = call_with_options(lambda **kw: module.run(out, **kw), kwargs, spec,
                                    known - {"out_dir"})
    formatter = feature(module, "format_summary")
    if formatter is not None and isinstance(summary, dict):
        print(formatter(summary))
    else:
        _print_summary(summary)
    print(f"results in {out}")
    return 0


def _print_summary(summary):
    if isinstance(summary, dict):
        width = max((len(str(k)) for k in summary), default=0)
        for k, v in summary.items():
            print(f"{str(k):<{width}} : {v}")
    elif summary is not None:
        print(summary)


def _run_graph(spec, settings, out_dir):
    """Simulate a factory's (or file's) BondGraph with its defaults; write
    ``states.csv`` and ``states.png``; print a summary."""
    import numpy as np

    from .. import progress
    from ..equations import derive_equations
    from ..plotting import plot
    from ..results import to_csv
    import warnings
    t_end = _t_end(settings.pop("t_end", 10.0))
    points = settings.pop("points", 501)
    if not is_integer(points) \
            or not 2 <= points <= MAX_POINTS:
        raise UsageError(f"--set points={points!r}: expected a whole number from 2 to "
                          f"{MAX_POINTS}")
    method = settings.pop("method", "RK45")
    if method not in METHODS:
        raise UsageError(f"--set method={method!r}: expected one of {', '.join(METHODS)}")
    graph = resolve_model(spec)
    eqs = derive_equations(graph)
    params, x0, inputs = {}, {}, {}
    for name, value in settings.items():
        if not is_finite_number(value):
            raise UsageError(f"--set {name}={value!r}: expected a finite number")
        if name in eqs.parameter_names:
            params[name] = value
        elif name in eqs.state_names:
            x0[name] = value
        elif name in eqs.input_names:
            inputs[name] = value
        else:
            known = ["t_end", "points", "method", *eqs.parameter_names, *eqs.state_names,
                     *eqs.input_names]
            raise UsageError(
                f"--set {name}: not t_end, points, method, a parameter "
                f"{list(eqs.parameter_names)}, a state {list(eqs.state_names)} or an input "
                f"{list(eqs.input_names)}{did_you_mean(name, known)}")
    zero_inputs = [n for n in eqs.input_names if n not in inputs]
    inputs.update({n: 0.0 for n in zero_inputs})
    with warnings.catch_warnings():
        # Overflow warnings of a failing run: the SimulationError names the state.
        warnings.simplefilter("ignore", RuntimeWarning)
        result = progress.simulate(eqs, (0.0, t_end), x0=x0 or None, inputs=inputs,
                                   params=params, method=method,
                                   t_eval=np.linspace(0.0, t_end, points))
        names = list(result.state_names) + ["H"]
        final = result.evaluate(names)
    _check_finite(final, result.t, graph.name)
    out = out_dir or os.path.join("out", graph.name)
    os.makedirs(out, exist_ok=True)
    csv_path = to_csv(result, os.path.join(out, "states.csv"), energy=True)
    png_path = os.path.join(out, "states.png")
    plot(result, names, title=f"{graph.name}", path=png_path)
    print(f"model {graph.name}: {len(eqs.states)} states, simulated 0 .. {t_end:g} s "
          f"({result.nfev} rhs evaluations, {method})")
    if zero_inputs:
        print(f"inputs set to 0: {', '.join(zero_inputs)}")
    for n in names:
        print(f"  {n} at t = {t_end:g}: {final[n][-1]:.6g}")
    print(f"wrote {csv_path}")
    print(f"wrote {png_path}")
    return 0


#: Largest number of output points ``run`` accepts (rows of states.csv).
MAX_POINTS = 1_000_000
#: Integration methods ``run`` accepts (those of scipy's solve_ivp).
METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")


def _t_end(value):
    if not is_finite_number(value) or value <= 0:
        raise UsageError(f"--set t_end={value!r}: expected a finite number of seconds > 0")
    return float(value)


def _check_finite(columns, t, name):
    """SimulationError naming the first column (and time) that is not finite:
    nothing is written then."""
    import numpy as np

    from ..exceptions import SimulationError
    for col, values in columns.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            j = int(bad[0])
            raise SimulationError(f"'{name}': {col} is {values[j]} at t = {t[j]:g}; nothing "
                                  f"was written (the model left its finite range)",
                                  t=float(t[j]), state=col)


