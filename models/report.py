"""Shared post-processing of the drill-string cases: modal RMS tables, twist
fields, speeds along the string, and CSV/PNG writing through the library's
atomic writers."""

import os

import numpy as np

from bondgraph_components.drillstring.modes import sine_shapes

__all__ = ["case_main", "coordinate_names", "modal_rms", "twist_field", "spin_speeds", "write_csv",
           "save_figure", "lateral_tip", "default_out", "default_out_of"]


def default_out(case, cross_section="ring"):
    """The folder a case writes to when none is given: ``out/<case>`` for the
    ring section, ``out/<case>-paper`` for the paper's, ``out/<case>-e<m>``
    for an eccentricity in metres, so that runs of two sections do not
    overwrite each other's figures.

    Parameters
    ----------
    case : str
        ``"case1"``, ...
    cross_section : {"ring", "paper"} or float
    """
    if cross_section in (None, "ring"):
        return os.path.join("out", case)
    tag = cross_section if isinstance(cross_section, str) else f"e{float(cross_section):g}"
    return os.path.join("out", f"{case}-{tag}")


def default_out_of(case):
    """A case module's ``default_out`` (bondgraph.cases: default_out): the
    folder of :func:`default_out` for ``case``, one per cross-section."""
    def folder(cross_section="ring", **options):
        return default_out(case, cross_section)
    folder.__name__ = folder.__qualname__ = "default_out"
    folder.__doc__ = (f"The folder ``run`` and ``bondgraph run {case}`` write to when none "
                      f"is given: one per cross-section (:func:`bondgraph_models.report."
                      f"default_out`); the other options share it.")
    return folder


def coordinate_names(eqs):
    """The string's coordinate names, in order (``x, y, z, theta, qx1, ...``)."""
    prefix = "q_string.ds."
    return [s[len(prefix):] for s in eqs.state_names if s.startswith(prefix)]


def modal_rms(result, eqs):
    """RMS over the run of each modal coordinate, by group: the Table 2 analogue.

    Returns ``{group: [rms of mode 1, mode 2, ...]}`` for groups ``qx, qy, qz, qpsi``.
    """
    out = {}
    for c in coordinate_names(eqs):
        for group in ("qpsi", "qx", "qy", "qz"):
            if c.startswith(group) and c[len(group):].isdigit():
                out.setdefault(group, []).append(
                    float(np.sqrt(np.mean(result[f"q_string.ds.{c}"] ** 2))))
                break
    return out


def _psi_coords(eqs):
    return [c for c in coordinate_names(eqs) if c.startswith("qpsi")]


def twist_field(result, eqs, depths, L, index="corrected"):
    """``ψ(z, t)`` and ``ψ̇(z, t)`` on ``depths`` (rows) × time (columns); ``index`` is
    the model's torsional mode index (physics note 1)."""
    coords = _psi_coords(eqs)
    Y = sine_shapes(len(coords), np.asarray(depths, dtype=float) / L, index=index)
    q = np.array([result[f"q_string.ds.{c}"] for c in coords])
    v = np.array(list(result.evaluate([f"f_string.ds.{c}" for c in coords]).values()))
    return Y.T @ q, Y.T @ v


def spin_speeds(result, eqs, L, index="corrected"):
    """Absolute spin rate at the top and at the bit: ``θ̇`` and ``θ̇ + ψ̇(L)``."""
    coords = _psi_coords(eqs)
    names = ["f_string.ds.theta"] + [f"f_string.ds.{c}" for c in coords]
    vals = result.evaluate(names)
    top = vals["f_string.ds.theta"]
    Y = sine_shapes(len(coords), np.array([1.0]), index=index)[:, 0]
    bit = top + sum(Y[i] * vals[f"f_string.ds.{c}"] for i, c in enumerate(coords))
    return top, bit


def lateral_tip(result, model, z=None):
    """Centre-line lateral position at depth ``z`` (default the bit) over time."""
    import sympy
    string = model.string
    z = string.section.L if z is None else z
    X, Y, _ = string.position(z)
    prefix = "q_string."
    names = result.state_names
    # The expressions are in the sub-model's symbols (q_ds.*); rename to the run's.
    subs = {s: sympy.Symbol(prefix + s.name[2:]) for s in (X.free_symbols | Y.free_symbols)}
    args = sorted({subs[s] for s in subs}, key=lambda s: s.name)
    fx = sympy.lambdify(args, X.xreplace(subs), "numpy")
    fy = sympy.lambdify(args, Y.xreplace(subs), "numpy")
    vals = [result.x[names.index(a.name)] for a in args]
    return np.broadcast_to(fx(*vals), result.t.shape), np.broadcast_to(fy(*vals), result.t.shape)


def write_csv(path, header, rows):
    """Write a CSV table with the library's atomic writer
    (:func:`bondgraph.results.atomic_write`: complete or not at all, and the
    permissions a new file gets under the umask)."""
    from bondgraph.results import atomic_write
    with atomic_write(path, "w") as fh:
        fh.write(",".join(header) + "\n")
        for row in rows:
            fh.write(",".join(_fmt(v) for v in row) + "\n")


def _fmt(v):
    if isinstance(v, (float, np.floating)):
        return f"{v:.10g}"
    return str(v)


def save_figure(fig, path):
    """Save a matplotlib figure with the library's atomic writer
    (:func:`bondgraph.plotting.save_figure`), then close it."""
    import matplotlib.pyplot as plt

    from bondgraph.plotting import save_figure as save
    try:
        save(fig, path, dpi=110)
    finally:
        plt.close(fig)


def case_main(module, argv=None):
    """The command line of a case module: ``python -m bondgraph_models.caseN [--out DIR]
    [--t-end T] [--cross-section ring|paper] [--backend auto|compiled|numpy]``.

    ``module`` provides ``run``, ``format_summary``, ``__doc__`` and its
    defaults through ``run``'s signature.
    """
    import argparse
    import inspect
    import sys

    defaults = inspect.signature(module.run).parameters
    spec = getattr(module, "__spec__", None)   # "__main__" under python -m
    name = (spec.name if spec else module.__name__).rsplit(".", 1)[-1]
    parser = argparse.ArgumentParser(prog=f"python -m bondgraph_models.{name}", description=module.__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=None,
                        help=f"output folder (default {default_out(name)}, "
                             f"{default_out(name, 'paper')} for the paper section)")
    parser.add_argument("--t-end", type=float, default=defaults["t_end"].default,
                        help="simulated time [s] (default %(default)s)")
    parser.add_argument("--cross-section", default="ring", choices=["ring", "paper"],
                        help="ring: the physical thin ring (default; no twist-lateral "
                             "coupling); paper: the paper's eccentric line mass (stiff, "
                             "whirls; docs/physics.md note 5)")
    parser.add_argument("--backend", default="auto", choices=["auto", "compiled", "numpy"],
                        help="auto: compiled if a C compiler is found, else numpy")
    parser.add_argument("--progress", action="store_true", default=None,
                        help="report the build's stages (graph, derivation, code generation, "
                             "compilation) on standard error even off a terminal")
    args = parser.parse_args(argv)
    from bondgraph.progress import build_stages
    with build_stages(f"{name} ({args.cross_section} section)", args.progress):
        summary = module.run(args.out or default_out(name, args.cross_section),
                             t_end=args.t_end, cross_section=args.cross_section,
                             backend=args.backend)
    sys.stdout.write(module.format_summary(summary) + "\n")
    return 0
