"""Simulation results to tables and files: a data frame, CSV and NPZ.

Every file is written atomically: the content goes to a temporary file in the
target's directory, which then replaces the target with :func:`os.replace`.
An interrupted or failed write therefore never leaves a half-written file at
the target path, and a previous file there stays intact until the new one is
complete.

pandas is an optional dependency (``pip install bondgraph-drillstring[pandas]``),
imported only by :func:`to_dataframe`.

Examples
--------
>>> import os, tempfile
>>> path = os.path.join(tempfile.mkdtemp(), "note.txt")
>>> with atomic_write(path) as fh:
...     _ = fh.write("done")
>>> open(path).read()
'done'
"""

from __future__ import annotations

import contextlib
import os
import tempfile

import numpy as np

from .exceptions import MissingDependencyError, ModelFileError, ParameterError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence
    from typing import ContextManager

    import pandas
    from .simulate import SimulationResult

__all__ = ["atomic_write", "columns", "to_dataframe", "to_csv", "to_npz", "read_csv",
           "read_npz"]


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w",
                 encoding: str | None = None) -> ContextManager:
    """Open a temporary file next to ``path``; on success it replaces ``path``.

    Parameters
    ----------
    path : str or os.PathLike
    mode : {"w", "wb"}
    encoding : str, optional
        For text mode (default UTF-8).

    Yields
    ------
    file
        The temporary file, open for writing. If the ``with`` block raises,
        the temporary file is removed and ``path`` is left untouched.
    """
    if mode not in ("w", "wb"):
        raise ParameterError(f"atomic_write: mode {mode!r}; expected 'w' or 'wb'")
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.", suffix=".tmp",
                               dir=directory)
    try:
        if mode == "w":
            fh = os.fdopen(fd, mode, encoding=encoding or "utf-8", newline="")
        else:
            fh = os.fdopen(fd, mode)
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _file_mode(path))
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _file_mode(path):
    """The mode of the existing file, else what a new file gets under the umask
    (mkstemp makes its file private)."""
    try:
        return os.stat(path).st_mode & 0o7777
    except OSError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o666 & ~mask


def columns(result: SimulationResult, names: Sequence[str] | None = None,
            energy: bool = False) -> dict:
    """Time, states and the named outputs of a SimulationResult, as an ordered
    dict of 1-D arrays (``"t"`` first).

    Parameters
    ----------
    result : SimulationResult
    names : sequence of str, optional
        States and outputs to include (default: every state).
    energy : bool
        Also include the stored energy ``"H"``.
    """
    if names is None:
        names = list(result.state_names)
    names = list(names)
    if energy and "H" not in names:
        names.append("H")
    values = result.evaluate(names) if names else {}
    out = {"t": np.asarray(result.t, dtype=float)}
    for n in names:
        if n == "t":
            continue
        out[n] = np.asarray(values[n], dtype=float)
    return out


def to_dataframe(result: SimulationResult, names: Sequence[str] | None = None,
                 energy: bool = False) -> pandas.DataFrame:
    """A pandas DataFrame indexed by time ``t`` with one column per name.

    Parameters
    ----------
    result, names, energy
        As for :func:`columns`.

    Raises
    ------
    MissingDependencyError
        If pandas is not installed.
    """
    try:
        import pandas as pd
    except ImportError:
        raise MissingDependencyError(
            "to_dataframe needs pandas, which is not installed; install it with "
            "'pip install pandas' (or the 'pandas' extra of this package)") from None
    cols = columns(result, names, energy)
    t = cols.pop("t")
    return pd.DataFrame(cols, index=pd.Index(t, name="t"))


def _write_csv(fh, header, data):
    """Write the header line and rows (full float precision)."""
    fh.write(",".join(header) + "\n")
    for row in data:
        fh.write(",".join(repr(float(v)) for v in row) + "\n")


def to_csv(result: SimulationResult, path: str | os.PathLike,
           names: Sequence[str] | None = None, energy: bool = False) -> str | os.PathLike:
    """Write time, states (or ``names``) and optionally ``H`` to a CSV file,
    atomically; the header row holds the names. Returns the path.

    Parameters
    ----------
    result, names, energy
        As for :func:`columns`.
    path : str or path-like
    """
    cols = columns(result, names, energy)
    for n in cols:
        if "," in n or "\n" in n:
            raise ParameterError(f"column name {n!r} cannot be written to CSV")
    data = np.column_stack(list(cols.values())) if cols else np.empty((0, 0))
    with atomic_write(path, "w") as fh:
        _write_csv(fh, list(cols), data)
    return path


def to_npz(result: SimulationResult, path: str | os.PathLike,
           names: Sequence[str] | None = None, energy: bool = False) -> str | os.PathLike:
    """Write the columns of :func:`columns` to a NumPy ``.npz`` archive,
    atomically, plus ``state_names``. Returns the path.

    Parameters
    ----------
    result, names, energy
        As for :func:`columns`.
    path : str or path-like
    """
    cols = columns(result, names, energy)
    arrays = dict(cols)
    arrays["state_names"] = np.array(result.state_names, dtype=str)
    with atomic_write(path, "wb") as fh:
        np.savez(fh, **arrays)
    return path


def read_csv(path: str | os.PathLike) -> dict:
    """Read a CSV file written by :func:`to_csv` into a dict of arrays.

    Parameters
    ----------
    path : str or path-like
    """
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline().rstrip("\n").split(",")
            rows = [line.rstrip("\n").split(",") for line in fh if line.strip()]
    except OSError as exc:
        raise ModelFileError(f"cannot read '{path}': {exc}") from None
    try:
        data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    except ValueError as exc:
        raise ModelFileError(f"'{path}' is not a table written by to_csv: {exc}") from None
    return {name: data[:, i] for i, name in enumerate(header)}


def read_npz(path: str | os.PathLike) -> dict:
    """Read an archive written by :func:`to_npz` into a dict of arrays.

    Parameters
    ----------
    path : str or path-like
    """
    with np.load(os.fspath(path), allow_pickle=False) as data:
        return {k: data[k] for k in data.files}
