"""The driver of a parameter study: check everything, then run the points in
blocks on an executor, journal them as they finish, and assemble the dataset.

The order of :func:`sweep`:

1. Load the model with the fixed build options (from the cache when warm),
   and sort every swept name into a *parameter* (an entry of the parameter
   vector: no rebuild), an initial *state*, a constant *input*, or a build
   *option* (one build per distinct combination, through the model cache).
   Unknown names, names both swept and fixed, metrics of quantities the model
   does not have, and every option combination that does not build are
   refused here, before any point runs, with a
   :class:`~bondgraph.exceptions.DesignError` naming the entry.
   Before that, the design's size: more than ``max_points`` points, or
   results that would not fit in memory, are refused before the design's
   columns take any (:mod:`bondgraph.sweep.budget`).
2. With ``out``: lock the directory (:class:`~bondgraph.sweep.directory.StudyLock`:
   a second study into it is refused, naming the holder's pid), write the
   request and its fingerprint (``sweep.json``) and the design
   (``design.npz``), or, with ``resume=True``, check that the directory holds
   the same request, its design file and a journal whose every record is this
   study's and well formed (else a
   :class:`~bondgraph.sweep.directory.StudyDirectoryError` naming the file),
   and read which points the journal has.
3. Hand out blocks of points (:func:`bondgraph.sweep.worker.run_chunk`),
   sized so that one takes about :data:`TARGET_SECONDS` on a worker, at most
   two per worker in flight (so the driver's memory does not grow with the
   number of points); append each finished block to the journal (fsync'd)
   before counting it done.
4. Assemble the :class:`~bondgraph.sweep.dataset.SweepResult` and write
   ``results.npz`` and ``results.csv`` atomically.

A kill at any moment loses at most the blocks in flight; ``resume=True``
runs exactly the points the journal does not hold. On Ctrl-C (or SIGTERM in
``bondgraph sweep``) the driver drops the queued blocks and ends its worker
processes rather than waiting for them; workers ignore SIGINT (the driver
handles it) and die with the driver even when it is killed with SIGKILL
(:mod:`bondgraph.sweep.executors`).
"""

import concurrent.futures as cf
import dataclasses
import hashlib
import json
import math
import os
import time

import numpy as np

from ..exceptions import BondGraphError, DesignError
from . import budget as _budget
from . import dataset as _dataset
from . import design as _design
from . import source as _source
from .design import Design
from .directory import StudyDirectoryError, StudyLock, checked_records, read_design_file
from .executors import open_executor
from .journal import Journal, read_records
from .metrics import Reduction, as_metric
from .worker import Job, run_chunk

__all__ = ["sweep", "split_settings", "TARGET_SECONDS", "SETTINGS"]

#: Wall time a block of points should take on a worker [s]: long enough that
#: scheduling and the journal's fsync are noise, short enough for a live
#: progress bar and little lost work on a kill.
TARGET_SECONDS = 0.5
#: Run settings (not sweepable), as accepted by the command line's --set.
SETTINGS = ("t_end", "points", "method", "rtol", "atol", "max_step", "first_step")
FORMAT = 1


def _classify(name, loaded, option_names, where):
    eqs = loaded.equations
    if name in eqs.parameter_names:
        return "parameter"
    if name in eqs.state_names:
        return "state"
    if name in eqs.input_names:
        return "input"
    if name in SETTINGS:
        raise DesignError(f"{where} '{name}': a run setting cannot be swept; give it as "
                          f"{name}=... (--set)")
    # A case may declare options that only set parameters (bondgraph_models.drilling:
    # rpm, wob): swept without a rebuild.
    if name in (getattr(loaded.case, "tunable", None) or {}):
        return "tuned"
    if option_names is None or name in option_names:
        return "option"
    raise DesignError(
        f"{where} '{name}' is not a parameter, state, input or build option of "
        f"'{eqs.name}'; parameters are {list(eqs.parameter_names)}, states "
        f"{list(eqs.state_names)}, inputs {list(eqs.input_names)}, options "
        f"{sorted(option_names)}")


def _check_fixed(loaded, params, x0, inputs):
    eqs = loaded.equations
    for what, given, names in (("params", params, eqs.parameter_names),
                               ("x0", x0, eqs.state_names),
                               ("inputs", inputs, eqs.input_names)):
        for name in given:
            if name not in names:
                raise DesignError(f"{what} entry '{name}' is not one of the "
                                  f"{what[:-1] if what != 'x0' else 'state'}s of "
                                  f"'{eqs.name}': {list(names)}")


def _quantities(eqs):
    return set(eqs.state_names) | set(eqs.outputs) | {"H"}


def _canonical(value):
    if callable(value):
        return f"<function {getattr(value, '__module__', '?')}." \
               f"{getattr(value, '__qualname__', '?')}>"
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in sorted(value.items(), key=str)}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_canonical(v) for v in value]
    if isinstance(value, float):
        return repr(value)
    return repr(value)


def _request(source, design, job):
    """What identifies a study (and so decides whether a directory may be resumed)."""
    from ..version import __version__
    te = np.ascontiguousarray(job.t_eval, dtype="<f8")
    return {"format": FORMAT, "version": __version__, "model": source.key,
            "backend": source.backend, "design": design.fingerprint(),
            "options": _canonical(job.options), "params": _canonical(job.params),
            "x0": _canonical(job.x0), "inputs": _canonical(job.inputs),
            "metrics": [m.identity() for m in job.metrics], "keep": list(job.keep),
            "t_span": [repr(float(v)) for v in job.t_span],
            "t_eval": hashlib.sha256(te.tobytes()).hexdigest(), "method": job.method,
            "rtol": repr(job.rtol), "atol": _canonical(job.atol),
            "solver_options": _canonical(job.solver_options)}


def _fingerprint(request):
    return hashlib.sha256(json.dumps(request, sort_keys=True).encode()).hexdigest()


def _prepare_out(out, source, design, job, resume):
    """Create or reopen the study directory (locked by the caller); returns
    the fingerprint of the study and the set of finished indices.

    Everything the directory holds is checked here, before any point runs:
    a journal without a manifest, a journal record of another study or with
    a crafted index, a lost or damaged design file are refused by name
    (:class:`~bondgraph.sweep.directory.StudyDirectoryError`)."""
    from ..results import atomic_write
    request = _request(source, design, job)
    fp = _fingerprint(request)
    manifest = _dataset.read_manifest(out)
    journal = os.path.join(out, _dataset.FILES["journal"])
    if manifest is None:
        if os.path.exists(journal) and os.path.getsize(journal):
            raise StudyDirectoryError(
                journal, f"'{journal}' exists but '{out}' has no "
                         f"{_dataset.FILES['manifest']}: the journal is another study's "
                         f"or what is left of a damaged one; move it away or choose "
                         f"another directory")
    else:
        if not resume:
            records, _ = read_records(journal)
            n_done = sum(len(a.get("index", ())) for a, _ in records)
            raise DesignError(f"'{out}' already holds a parameter study ({n_done} of "
                              f"{manifest.get('points', '?')} points done); resume it with "
                              f"resume=True (--resume) or choose another directory")
        if manifest.get("fingerprint") != fp:
            old = manifest.get("request", {})
            old = old if isinstance(old, dict) else {}
            diff = sorted(k for k in set(old) | set(request) if old.get(k) != request.get(k))
            raise DesignError(f"'{out}' holds a different parameter study (differs in "
                              f"{diff}); resume only the same study, or choose another "
                              f"directory")
        _dataset.check_manifest(out, manifest)
        path = os.path.join(out, _dataset.FILES["design"])
        cols = read_design_file(path, manifest)
        if any(not np.array_equal(cols[n], design.columns[n]) for n in design.names):
            raise StudyDirectoryError(path, f"'{path}' does not hold the points of this "
                                            f"study (it was changed since the study began)")
        records, _ = read_records(journal)
        return fp, checked_records(journal, records, manifest, design.size)
    with atomic_write(os.path.join(out, _dataset.FILES["design"]), "wb") as fh:
        np.savez(fh, **{n: design.columns[n] for n in design.names})
    manifest = {"format": FORMAT, "fingerprint": fp, "request": request,
                "model": source.spec, "points": design.size, "design": design.describe(),
                "metrics": [m.name for m in job.metrics], "keep": list(job.keep),
                "t_eval": np.asarray(job.t_eval, dtype=float).tolist(), "complete": False}
    _write_manifest(out, manifest)
    return fp, set()


def _write_manifest(out, manifest):
    from ..results import atomic_write
    with atomic_write(os.path.join(out, _dataset.FILES["manifest"]), "w") as fh:
        json.dump(manifest, fh, indent=1)


def _option_groups(job, design, kinds):
    """Flat indices grouped by their combination of swept build options."""
    opt_names = [n for n in design.names if kinds[n] == "option"]
    if not opt_names:
        return {(): np.arange(design.size)}
    keys = np.column_stack([design.columns[n] for n in opt_names])
    combos, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = np.asarray(inverse).reshape(-1)
    return {tuple(c): np.flatnonzero(inverse == g) for g, c in enumerate(combos)}


def _check_combinations(job, design, kinds, groups, base):
    """Build every option combination once (warming the cache for the workers)
    and check the swept names against each model (``base``: the model with the
    fixed options)."""
    from .worker import _options_of
    opt_names = [n for n in design.names if kinds[n] == "option"]
    if not opt_names:
        return
    for combo, idx in groups.items():
        row = np.array([design.columns[n][idx[0]] for n in design.names])
        options = _options_of(job, row)
        try:
            loaded = _source.load(job.source, options)
        except Exception as exc:          # whatever the factory raises for bad options
            shown = {n: options[n] for n in opt_names}
            eqs = base.equations
            raise DesignError(f"design entries {shown}: the model does not build with "
                              f"these options: {type(exc).__name__}: {exc} (names that "
                              f"are no parameter, state or input of '{eqs.name}' are taken "
                              f"as build options; its parameters are "
                              f"{list(eqs.parameter_names)})") from None
        for name in design.names:
            if kinds[name] != "option" and _classify(name, loaded, set(), "design entry") \
                    != kinds[name]:
                raise DesignError(f"design entry '{name}' is a {kinds[name]} of the model "
                                  f"with the fixed options {job.options}, but not with "
                                  f"{options}")


def split_settings(model, settings, backend="auto"):
    """Sort ``--set`` values into keyword arguments of :func:`sweep`: run
    settings (``t_end``, ``points``, ``method``, ...), ``params``, ``x0``,
    ``inputs`` and build ``options``.

    Names are looked up in the model built with its default options; names
    that are none of its parameters, states or inputs are build options (and
    refused if the factory's signature shows it has no such option).
    """
    src = _source.model_source(model, backend)
    out = {k: settings[k] for k in SETTINGS if k in settings}
    solver = {k: out.pop(k) for k in ("max_step", "first_step") if k in out}
    if solver:
        out["solver_options"] = solver
    rest = {k: v for k, v in settings.items() if k not in SETTINGS}
    if not rest:
        return out
    option_names = src.option_names()
    known = {k for k in rest if option_names is not None and k in option_names}
    try:
        loaded = _source.load(src, {k: rest[k] for k in known})
    except Exception as exc:              # whatever the factory raises for bad options
        raise DesignError(f"--set {sorted(known)}: the model {src.spec!r} does not build "
                          f"with these options: {exc}") from None
    eqs = loaded.equations
    groups = dict(params={}, x0={}, inputs={}, options={})
    for name, value in rest.items():
        if name in known:
            groups["options"][name] = value
        elif name in eqs.parameter_names:
            groups["params"][name] = value
        elif name in eqs.state_names:
            groups["x0"][name] = value
        elif name in eqs.input_names:
            groups["inputs"][name] = value
        elif option_names is None:
            groups["options"][name] = value
        else:
            raise DesignError(
                f"--set {name}: not a run setting {list(SETTINGS)}, a parameter "
                f"{list(eqs.parameter_names)}, a state {list(eqs.state_names)}, an input "
                f"{list(eqs.input_names)} or a build option {sorted(option_names)} of "
                f"'{eqs.name}'")
    out.update({k: v for k, v in groups.items() if v})
    return out


def _resolve_time(t_end, t_span, t_eval, points):
    if t_span is None:
        t_end = 10.0 if t_end is None else t_end
        t_span = (0.0, t_end)
    try:
        t0, t1 = (float(v) for v in t_span)
    except (TypeError, ValueError):
        raise DesignError(f"t_span = {t_span!r}; expected (t0, t1)") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise DesignError(f"t_span = ({t0:g}, {t1:g}); expected finite t1 > t0")
    if t_eval is None:
        if isinstance(points, bool) or not isinstance(points, (int, np.integer)) \
                or not 2 <= points <= _design.MAX_POINTS:
            raise DesignError(f"points = {points!r}; expected an integer from 2 to "
                              f"{_design.MAX_POINTS} (output times per point)")
        t_eval = np.linspace(t0, t1, int(points))
    t_eval = np.asarray(t_eval, dtype=float).reshape(-1)
    if t_eval.size == 0 or np.any(np.diff(t_eval) <= 0) or t_eval[0] < t0 \
            or t_eval[-1] > t1:
        raise DesignError("t_eval: expected increasing output times within t_span")
    return (t0, t1), t_eval


def sweep(model, design, metrics=(), keep=(), *, t_end=None, t_span=None, t_eval=None,
          points=501, params=None, x0=None, inputs=None, options=None, method="RK45",
          rtol=1e-6, atol=1e-9, solver_options=None, executor=None, jobs=None, out=None,
          resume=False, batch="auto", chunk_size=None, progress=None, backend="auto",
          max_points=None, labels=None):
    """Run a parameter study: integrate ``model`` at every point of ``design``.

    Parameters
    ----------
    model : str, callable, StateEquations or numeric model
        A registered case (``"case1"``), a ``"module:function"`` factory, a
        model file, a factory function (called with build ``options``; returns
        a BondGraph, StateEquations or ``(case, equations, numeric)``), or
        built equations (parameters, states and inputs may be swept, options not).
    design : Design
        :class:`~bondgraph.sweep.design.Grid`, ``Points``, ``Samples`` or a
        product of them, over parameter, initial-state, input or build-option names.
    metrics : sequence
        What to keep per point: :class:`~bondgraph.sweep.metrics.Metric`\\ s,
        text forms (``"max:H"``, ``"module:function"``), ``(name, fn)`` pairs or
        functions ``fn(result[, case]) -> float``.
    keep : sequence of str
        States or outputs whose whole trajectory (at ``t_eval``) is kept.
    t_end, t_span, t_eval, points
        Simulated interval (``t_span`` or ``(0, t_end)``, default 10 s) [s] and
        output times (``t_eval``, or ``points`` evenly spaced).
    params, x0, inputs, options : dict, optional
        Fixed parameter values, initial states, inputs (numbers, tables or
        functions of t) and build options.
    method, rtol, atol, solver_options
        As for :func:`bondgraph.simulate.simulate` (``solver_options`` e.g.
        ``{"max_step": 0.01}``).
    executor, jobs
        Where blocks run (see :mod:`bondgraph.sweep.executors`); default local
        processes, ``jobs`` of them (one per core).
    out : path, optional
        Study directory: journal, manifest and the consolidated files. Without
        it nothing is written and an interruption loses everything.
    resume : bool
        Continue the study in ``out``: only points its journal lacks are run.
    batch : {"auto", True, False}
        Integrate blocks in one batched C call (:mod:`bondgraph.numeric.batch`;
        compiled models, RK45, inputs as numbers or tables). ``"auto"``: when
        possible; True: refuse to run otherwise. Results are the same either way.
    chunk_size : int, optional
        Points per block (default: adapted to :data:`TARGET_SECONDS`).
    progress : bool or None
        Progress bar (None: on a terminal only; see :mod:`bondgraph.progress`).
    backend : {"auto", "compiled", "numpy"}
    max_points : int, optional
        Largest design run (default
        :data:`~bondgraph.sweep.design.MAX_POINTS`, a million points); a
        larger one, or one whose results would not fit in half the memory
        this process may use (:mod:`bondgraph.sweep.budget`), is refused
        before any work.
    labels : dict, optional
        Swept or metric name -> axis label of the plots, over those the
        model's module declares (``VARIABLES``, :mod:`bondgraph.metadata`:
        "top-drive set-point [rad/s]" for ``c_drive.setpoint``); kept in
        the result's ``labels`` and the study's manifest.

    Returns
    -------
    SweepResult

    Raises
    ------
    DesignError
        Before any point runs, for anything in the request that cannot work.
    MissingDependencyError
        ``progress=True`` without tqdm, before anything is built or written.
    """
    start = time.perf_counter()
    if not isinstance(design, Design):
        raise DesignError(f"design = {design!r}; expected a Grid, Points, Samples or a "
                          f"product of them")
    if design.size < 1:
        raise DesignError("the design has no points")
    if batch not in ("auto", True, False):
        raise DesignError(f"batch = {batch!r}; expected 'auto', True or False")
    if chunk_size is not None and (isinstance(chunk_size, bool) or
                                   not isinstance(chunk_size, int) or chunk_size < 1):
        raise DesignError(f"chunk_size = {chunk_size!r}; expected an integer >= 1")
    metrics, keep = tuple(metrics), tuple(keep)
    # Before anything is built or written: a bar asked for needs tqdm.
    from ..progress import require_tqdm
    require_tqdm(progress)
    t_span, t_eval = _resolve_time(t_end, t_span, t_eval, points)
    _budget.check(design, len(metrics), len(keep), t_eval.size,
                  _design.MAX_POINTS if max_points is None else max_points)
    src = _source.model_source(model, backend)
    options, params = dict(options or {}), dict(params or {})
    x0, inputs = dict(x0 or {}), dict(inputs or {})

    # 1. the model with the fixed options, and every name sorted and checked
    option_names = src.option_names()
    for name in options:
        if name in RESERVED or (option_names is not None and name not in option_names):
            raise DesignError(f"options entry '{name}': not a build option of "
                              f"{src.spec!r}; its options are {sorted(option_names or ())}")
    try:
        base = _source.load(src, options)
    except DesignError:
        raise
    except Exception as exc:              # whatever the factory raises for bad options
        raise DesignError(f"the model {src.spec!r} does not build with options "
                          f"{options}: {type(exc).__name__}: {exc}") from None
    _check_fixed(base, params, x0, inputs)
    _check_solver_settings(base, t_span, method, rtol, atol, solver_options)
    kinds = {n: _classify(n, base, option_names, "design entry") for n in design.names}
    for name in design.names:
        fixed = [w for w, d in (("params", params), ("x0", x0), ("inputs", inputs),
                                ("options", options)) if name in d]
        if fixed:
            raise DesignError(f"design entry '{name}' is swept and also fixed in {fixed[0]}; "
                              f"give it in one place")
    metric_list = tuple(as_metric(m, base.module) for m in metrics)
    seen = set()
    for m in metric_list:
        if m.name in seen:
            raise DesignError(f"metric name '{m.name}' given twice")
        seen.add(m.name)
        if isinstance(m.fn, Reduction) and m.fn.quantity not in _quantities(base.equations):
            raise DesignError(f"metric '{m.name}': '{base.equations.name}' has no state or "
                              f"output '{m.fn.quantity}'; states are "
                              f"{list(base.equations.state_names)}, outputs "
                              f"{sorted(base.equations.outputs)[:30]}... and H")
    keep = tuple(keep)
    for name in keep:
        if name not in _quantities(base.equations):
            raise DesignError(f"keep entry '{name}': '{base.equations.name}' has no state or "
                              f"output of that name")
    if not metric_list and not keep:
        raise DesignError("nothing to keep: give metrics (e.g. 'final:NAME') or keep=[names]")
    labels = _labels(base, design, metric_list, labels, src)
    job = Job(source=src, names=tuple(design.names), kinds=kinds, t_span=t_span,
              t_eval=t_eval, metrics=metric_list, keep=keep, options=options, params=params,
              x0=x0, inputs=inputs, method=method, rtol=float(rtol), atol=atol,
              solver_options=dict(solver_options or {}), batch=batch)
    _check_run_settings(job, base)
    groups = _option_groups(job, design, kinds)
    _check_combinations(job, design, kinds, groups, base)

    handle = open_executor(executor, jobs)      # a bad executor is refused here, too

    # 2. the study directory: locked until the dataset is written
    lock, fp, done = None, None, set()
    try:
        if out is not None:
            lock = StudyLock(out)
            fp, done = _prepare_out(os.fspath(out), src, design, job, resume)
    except BaseException:
        handle.close(cancel=True)
        if lock is not None:
            lock.release()
        raise
    try:
        return _run(handle, job, design, groups, done, fp, out, chunk_size, progress,
                    base, start, labels)
    finally:
        if lock is not None:
            lock.release()


def _labels(base, design, metrics, given, src):
    """Axis labels of the swept names and metrics: the model module's table
    (:func:`bondgraph.metadata.declared`), then ``given`` over it."""
    from .. import metadata
    factory = src.spec.partition(":")[2] if src.kind == "factory" else \
        getattr(src.factory, "__name__", None)
    names = set(design.names) | {m.name for m in metrics}
    given = dict(given or {})
    for name, text in given.items():
        if name not in names or not isinstance(text, str):
            raise DesignError(f"label {name}={text!r}: expected a swept name or a metric "
                              f"({sorted(names)}) and a text")
    table = metadata.declared(base.module, factory)
    out = {n: metadata.label(n, table) for n in design.names}
    out.update({m.name: metadata.metric_label(m, table) for m in metrics})
    out.update(given)
    return {k: v for k, v in out.items() if v != k}


def _run(handle, job, design, groups, done, fp, out, chunk_size, progress, base, start,
         labels):
    """Steps 3 and 4 of :func:`sweep`: the blocks, then the dataset."""
    from .. import progress as _progress
    todo = [idx[~np.isin(idx, list(done))] if done else idx for idx in groups.values()]
    todo = [idx for idx in todo if idx.size]
    n_todo = int(sum(idx.size for idx in todo))
    if not n_todo:
        handle.close()
        handle = None

    # 3. the blocks
    stats = dict(computed=0, resumed=len(done), failed=0, paths=set(),
                 executor=handle.kind if handle else None)
    desc = f"sweep {base.equations.name}"
    journal = None
    try:
        memory = None if out is not None else _Memory(design, job)
        journal = Journal(os.path.join(out, _dataset.FILES["journal"])) \
            if out is not None and n_todo else None
        with _progress.bar(design.size, desc, progress, unit="pt", initial=len(done)) as bar:
            for res in _schedule(handle, job, design, todo, chunk_size):
                if journal is not None:
                    arrays = {"index": res.index, "ok": res.ok, "metrics": res.metrics}
                    if res.trajectories is not None:
                        arrays["trajectories"] = res.trajectories
                    journal.append(arrays, {"study": fp, "errors": {
                        str(k): v for k, v in res.errors.items()}})
                else:
                    memory.add(res)
                stats["computed"] += len(res.index)
                stats["failed"] += len(res.errors)
                if res.path:
                    stats["paths"].add(res.path)
                bar.update(len(res.index))
                bar.set_postfix_str(f"failed {stats['failed']}")
    except BaseException:
        if handle is not None:
            handle.close(cancel=True)
        if journal is not None:
            journal.close()
        raise
    if handle is not None:
        handle.close()
    if journal is not None:
        journal.close()

    # 4. the dataset
    if out is not None:
        result = _dataset.collect(os.fspath(out), _dataset.read_manifest(os.fspath(out)),
                                  design)
        result.to_npz(os.path.join(out, _dataset.FILES["npz"]))
        result.to_csv(os.path.join(out, _dataset.FILES["csv"]))
        manifest = _dataset.read_manifest(os.fspath(out))
        manifest.update(complete=True, labels=labels)
        _write_manifest(os.fspath(out), manifest)
    else:
        result = memory.result()
    result = dataclasses.replace(result, labels=dict(labels))
    stats["paths"] = sorted(stats["paths"])
    stats["seconds"] = time.perf_counter() - start
    result.stats.update(stats)
    return result


#: Factory keywords that are not build options (see source.RESERVED_OPTIONS).
RESERVED = _source.RESERVED_OPTIONS


def _check_solver_settings(base, t_span, method, rtol, atol, solver_options):
    # The checks every integration path makes (bondgraph.numeric.options), once
    # before any point runs rather than failing in every point.
    from ..numeric import options as _opts
    try:
        _opts.validate_tol(rtol, atol, len(base.equations.state_names), stacklevel=4)
        _opts.validate_step_options(solver_options or {}, *t_span)
        _opts.validate_method(method)
    except BondGraphError as exc:
        raise DesignError(str(exc)) from None


def _check_run_settings(job, base):
    num = base.numeric
    if job.batch is True:
        from .worker import _Prepared
        if not _Prepared(job, base).batch_possible():
            raise DesignError("batch=True, but the batched C loop cannot run this study: it "
                              "needs a compiled model, method RK45, inputs as numbers or "
                              "tables and no solver options other than max_step/first_step")
    try:
        num.parameter_vector(job.params)
        num.state_vector(job.x0 or None)
    except BondGraphError as exc:
        raise DesignError(str(exc)) from None


def _schedule(handle, job, design, todo, chunk_size):
    """Yield ChunkResults as blocks finish; at most two blocks per worker in flight."""
    if handle is None:
        return
    ex, workers = handle.executor, max(1, handle.workers)
    queue = [idx for idx in todo]
    remaining = int(sum(idx.size for idx in queue))
    per_point = None                      # seconds, measured on the workers
    columns = np.column_stack([design.columns[n] for n in design.names])
    pending = set()

    def size():
        if chunk_size is not None:
            return chunk_size
        fair = max(1, math.ceil(remaining / (2 * workers)))
        if per_point is None:
            return max(1, min(fair, 8))
        return max(1, min(fair, int(TARGET_SECONDS / max(per_point, 1e-7))))

    def submit_next():
        nonlocal remaining
        idx = queue[0]
        n = min(size(), idx.size)
        take, queue[0] = idx[:n], idx[n:]
        if not queue[0].size:
            queue.pop(0)
        remaining -= n
        pending.add(ex.submit(run_chunk, job, take, columns[take]))

    while queue or pending:
        while queue and len(pending) < 2 * workers:
            submit_next()
        finished, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
        for f in finished:
            pending.discard(f)
            res = f.result()
            if len(res.index):
                measured = res.seconds / len(res.index)
                per_point = measured if per_point is None else 0.5 * (per_point + measured)
            yield res


class _Memory:
    """Results of a study without a directory, gathered in memory."""

    def __init__(self, design, job):
        n, shape = design.size, design.shape
        self.design, self.job, self.shape = design, job, shape
        self.metrics = np.full((n, len(job.metrics)), np.nan)
        self.ok = np.zeros(n, dtype=bool)
        self.done = np.zeros(n, dtype=bool)
        self.traj = np.full((n, len(job.keep), len(job.t_eval)), np.nan) if job.keep \
            else None
        self.errors = {}

    def add(self, res):
        self.metrics[res.index] = res.metrics
        self.ok[res.index] = res.ok
        self.done[res.index] = True
        if self.traj is not None:
            self.traj[res.index] = res.trajectories
        self.errors.update(res.errors)

    def result(self):
        shape, t = self.shape, np.asarray(self.job.t_eval)
        return _dataset.SweepResult(
            design=self.design,
            metrics={m.name: self.metrics[:, j].reshape(shape)
                     for j, m in enumerate(self.job.metrics)},
            ok=self.ok.reshape(shape), done=self.done.reshape(shape), errors=self.errors,
            t=t, trajectories={k: self.traj[:, j].reshape(shape + (t.size,))
                               for j, k in enumerate(self.job.keep)}
            if self.traj is not None else {})
