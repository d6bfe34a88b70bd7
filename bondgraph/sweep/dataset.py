"""The results of a parameter study as one labelled dataset, and its files.

A study's directory holds::

    sweep.json     what was asked (model, design, metrics, settings) and its
                   fingerprint; written atomically before the first point
    design.npz     the swept values of every point (flat index order)
    journal.bgj    finished points, appended as they finish (journal.py)
    results.npz    the consolidated dataset (written atomically at the end)
    results.csv    one row per point: index, swept values, ok, metrics, error

:class:`SweepResult` holds the metrics as arrays shaped like the design (a
grid's dimensions are its names; samples and point lists have one dimension,
``sample`` or ``point``), the failure mask and messages, and optionally the
trajectories at the output times. :meth:`SweepResult.to_xarray` turns it into
an :class:`xarray.Dataset` with the swept names as coordinates (the
``xarray`` extra); without xarray the NPZ and CSV files carry the same.
"""

import csv
import dataclasses
import io
import json
import os
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import MissingDependencyError, ModelFileError
from ..results import atomic_write
from . import design as _design
from .directory import StudyDirectoryError, checked_records, read_design_file
from .journal import read_records

__all__ = ["SweepResult", "load_sweep", "FILES"]

#: File names inside a study's directory.
FILES = dict(manifest="sweep.json", design="design.npz", journal="journal.bgj",
             npz="results.npz", csv="results.csv")


@dataclass(frozen=True)
class SweepResult:
    """The outcome of a parameter study.

    Attributes
    ----------
    design : Design
        The points (``design.columns[name]`` over the flat index).
    metrics : dict
        Metric name -> array shaped ``design.shape`` (NaN where a point failed
        or has not run).
    ok : ndarray of bool, shape ``design.shape``
        True where the point finished without error.
    done : ndarray of bool, shape ``design.shape``
        True where the point finished (with or without error).
    errors : dict
        Flat index -> error message of each failed point.
    t : ndarray
        The output times [s].
    trajectories : dict
        Kept name -> array of shape ``design.shape + (len(t),)``.
    out : str or None
        The study's directory.
    stats : dict
        ``computed`` (points run by this call), ``resumed`` (found finished),
        ``seconds`` (wall time of this call), ``paths`` (``batch``/``point``).
    labels : dict
        Swept or metric name -> axis label with its unit (what the model
        declares, :mod:`bondgraph.metadata`, and ``labels=`` of the study);
        the plots use them.
    """
    design: object
    metrics: dict
    ok: np.ndarray
    done: np.ndarray
    errors: dict
    t: np.ndarray
    trajectories: dict = field(default_factory=dict)
    out: object = None
    stats: dict = field(default_factory=dict)
    labels: dict = field(default_factory=dict)

    def __repr__(self):
        d = self.design
        shape = " x ".join(map(str, d.shape))

        def span(v):
            v = np.asarray(v, dtype=float)
            v = v[np.isfinite(v)]
            return f"{v.min():.4g} .. {v.max():.4g}" if v.size else "no finite value"
        metrics = ", ".join(f"{n} {span(v)}" for n, v in self.metrics.items())
        swept = ", ".join(f"{n} {span(d.columns[n])}" for n in d.names)
        kept = f", trajectories {list(self.trajectories)}" if self.trajectories else ""
        return (f"SweepResult({d.size} points ({shape}) over {swept}; metrics {metrics}; "
                f"{int(np.sum(self.done))} done, {self.n_failed} failed{kept}"
                + (f"; in {self.out!r}" if self.out else "") + ")")

    @property
    def n_failed(self):
        return len(self.errors)

    def __getitem__(self, name):
        """A metric, a trajectory or a swept column (shaped like the design)."""
        if name in self.metrics:
            return self.metrics[name]
        if name in self.trajectories:
            return self.trajectories[name]
        if name in self.design.columns:
            return self.design.columns[name].reshape(self.design.shape)
        raise KeyError(f"no metric, trajectory or swept name {name!r}; metrics are "
                       f"{list(self.metrics)}, swept {list(self.design.names)}")

    def error_array(self):
        """The error messages as a string array shaped like the design ('' if ok)."""
        out = np.full(self.design.size, "", dtype=object)
        for i, msg in self.errors.items():
            out[i] = msg
        return out.astype(str).reshape(self.design.shape)

    def table(self):
        """Columns of the point table: index, swept names, ok, metrics, error."""
        d = self.design
        cols = {"index": np.arange(d.size)}
        cols.update({n: d.columns[n] for n in d.names})
        cols["ok"] = self.ok.reshape(-1)
        cols.update({n: v.reshape(-1) for n, v in self.metrics.items()})
        cols["error"] = self.error_array().reshape(-1)
        return cols

    def to_xarray(self):
        """An :class:`xarray.Dataset`: the metrics, ``ok``, ``error`` and the
        trajectories (with a ``time`` dimension), the swept names as coordinates.

        Raises
        ------
        MissingDependencyError
            If xarray is not installed.
        """
        try:
            import xarray as xr
        except ImportError:
            raise MissingDependencyError(
                "SweepResult.to_xarray needs xarray, which is not installed; install it "
                "with 'pip install xarray' (or the 'xarray' extra of this package)") from None
        d = self.design
        dims = list(d.dims)
        coords = {}
        for name in d.names:
            if name in d.coords:
                coords[name] = (name, np.asarray(d.coords[name]))
            else:
                coords[name] = (dims, d.columns[name].reshape(d.shape))
        data = {n: (dims, v) for n, v in self.metrics.items()}
        data["ok"] = (dims, self.ok)
        data["error"] = (dims, self.error_array())
        for n, v in self.trajectories.items():
            data[n] = (dims + ["time"], v)
        if self.trajectories:
            coords["time"] = ("time", self.t)
        return xr.Dataset(data, coords=coords,
                          attrs={"failed": self.n_failed, "points": d.size})

    # -- files ---------------------------------------------------------------------------
    def to_npz(self, path):
        """Write the dataset to a NumPy archive, atomically (see :func:`load_sweep`)."""
        d = self.design
        arrays = {f"swept:{n}": d.columns[n] for n in d.names}
        arrays.update({f"metric:{n}": v for n, v in self.metrics.items()})
        arrays.update({f"trajectory:{n}": v for n, v in self.trajectories.items()})
        arrays.update(ok=self.ok, done=self.done, error=self.error_array(), t=self.t,
                      layout=np.array(json.dumps(d.describe())))
        with atomic_write(path, "wb") as fh:
            np.savez(fh, **arrays)
        return path

    def to_csv(self, path):
        """Write the point table (one row per point, full precision), atomically."""
        cols = self.table()
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(list(cols))
        names = list(cols)
        for i in range(self.design.size):
            row = []
            for n in names:
                v = cols[n][i]
                if n == "error":
                    row.append(str(v))
                elif n in ("index", "ok"):
                    row.append(int(v))
                else:
                    row.append(repr(float(v)))
            w.writerow(row)
        with atomic_write(path, "w") as fh:
            fh.write(buf.getvalue())
        return path


def _from_npz(path, out):
    with np.load(path, allow_pickle=False) as z:
        layout = json.loads(str(z["layout"]))
        cols = {n: z[f"swept:{n}"] for n in layout["names"]}
        d = _design.from_description(layout, cols)
        metrics = {k.partition(":")[2]: z[k] for k in z.files if k.startswith("metric:")}
        traj = {k.partition(":")[2]: z[k] for k in z.files if k.startswith("trajectory:")}
        err = z["error"].reshape(-1)
        errors = {int(i): str(err[i]) for i in np.flatnonzero(err != "")}
        return SweepResult(design=d, metrics=metrics, ok=z["ok"], done=z["done"],
                           errors=errors, t=z["t"], trajectories=traj, out=out)


def read_manifest(out):
    """The manifest of the study in ``out`` (None if there is none)."""
    path = os.path.join(out, FILES["manifest"])
    try:
        with open(path, encoding="utf-8") as fh:
            manifest = json.load(fh)
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        raise StudyDirectoryError(path, f"'{path}' is not a study manifest: {exc}") from None
    if not isinstance(manifest, dict):
        raise StudyDirectoryError(path, f"'{path}' is not a study manifest (not a JSON "
                                        f"object)")
    return manifest


def read_design(out, manifest):
    """The design of the study in ``out`` (a StudyDirectoryError naming the
    design file if it is lost or damaged)."""
    cols = read_design_file(os.path.join(out, FILES["design"]), manifest)
    return _design.from_description(manifest["design"], cols)


def check_manifest(out, manifest):
    path = os.path.join(out, FILES["manifest"])
    kinds = {"fingerprint": str, "design": dict, "metrics": list, "keep": list,
             "t_eval": list}
    for key, kind in kinds.items():
        if not isinstance(manifest.get(key), kind):
            raise StudyDirectoryError(path, f"'{path}': entry {key!r} is missing or not a "
                                            f"{kind.__name__}; the manifest is damaged")
    for key in ("names", "dims", "shape"):
        if not isinstance(manifest["design"].get(key), list):
            raise StudyDirectoryError(path, f"'{path}': design entry {key!r} is missing; "
                                            f"the manifest is damaged")


def collect(out, manifest, design, with_trajectories=True):
    """A SweepResult from the journal of an unfinished (or finished) study."""
    n = design.size
    metric_names = manifest["metrics"]
    keep = manifest["keep"]
    t = np.asarray(manifest["t_eval"], dtype=float)
    metrics = np.full((n, len(metric_names)), np.nan)
    ok = np.zeros(n, dtype=bool)
    done = np.zeros(n, dtype=bool)
    traj = np.full((n, len(keep), t.size), np.nan) if keep and with_trajectories else None
    errors = {}
    journal = os.path.join(out, FILES["journal"])
    records, _ = read_records(journal)
    checked_records(journal, records, manifest, n)
    for arrays, meta in records:
        idx = arrays["index"]
        done[idx] = True
        ok[idx] = arrays["ok"]
        metrics[idx] = arrays["metrics"]
        if traj is not None and "trajectories" in arrays:
            traj[idx] = arrays["trajectories"]
        for i, msg in meta.get("errors", {}).items():
            errors[int(i)] = msg
    # A point re-run after a failure would override its error (not done today).
    errors = {i: m for i, m in errors.items() if not ok[i]}
    shape = design.shape
    return SweepResult(
        design=design, metrics={m: metrics[:, j].reshape(shape)
                                for j, m in enumerate(metric_names)},
        ok=ok.reshape(shape), done=done.reshape(shape), errors=errors, t=t,
        trajectories={k: traj[:, j].reshape(shape + (t.size,)) for j, k in enumerate(keep)}
        if traj is not None else {}, out=out)


def load_sweep(out):
    """The results of the study in directory ``out``: the consolidated
    ``results.npz`` when the study finished, else what its journal holds
    (``result.done`` tells which points)."""
    out = os.fspath(out)
    npz = os.path.join(out, FILES["npz"])
    manifest = read_manifest(out)
    if manifest is None:
        if os.path.exists(npz):
            return _from_npz(npz, out)
        raise ModelFileError(f"'{out}' holds no parameter study (no {FILES['manifest']})")
    check_manifest(out, manifest)
    if os.path.exists(npz) and manifest.get("complete"):
        result = _from_npz(npz, out)
    else:
        result = collect(out, manifest, read_design(out, manifest))
    labels = manifest.get("labels")
    if isinstance(labels, dict):
        result = dataclasses.replace(result, labels={str(k): str(v)
                                                     for k, v in labels.items()})
    return result
