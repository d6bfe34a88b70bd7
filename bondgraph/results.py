"""Simulation results to tables and files: a data frame, CSV and NPZ.

Every file is written atomically: the content goes to a temporary file in the
target's directory, which then replaces the target with :func:`os.replace`.
An interrupted or failed write therefore never leaves a half-written file at
the target path, and a previous file there stays intact until the new one is
complete.

pandas is an optional dependency (``pip install bondgraph-drillstring[pandas]``),
imported only by :func:`to_dataframe`; so is pyarrow (the ``parquet`` extra),
imported only by :func:`write_parquet`, which keeps each column's unit and
description in the Parquet schema's field metadata.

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

import os

import numpy as np

from .atomic import atomic_write
from .exceptions import MissingDependencyError, ModelFileError, ParameterError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence

    import pandas
    from .simulate import SimulationResult

__all__ = ["atomic_write", "columns", "to_dataframe", "to_csv", "to_npz", "read_csv",
           "read_npz", "write_parquet", "require_parquet", "PARQUET_HINT"]

#: How to install what Parquet files need.
PARQUET_HINT = 'pip install -e ".[parquet]" (or \'pip install pyarrow\')'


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


def require_parquet(what: str = "a Parquet file") -> None:
    """Refuse early (before a simulation runs or a folder is made) when
    pyarrow, which writes Parquet files, is not installed.

    Parameters
    ----------
    what : str
        What needs it, for the message.

    Raises
    ------
    MissingDependencyError
        Naming the ``parquet`` extra.
    """
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise MissingDependencyError(
            f"{what} needs pyarrow, which is not installed; install the 'parquet' extra: "
            f"{PARQUET_HINT}") from None


def write_parquet(path: str | os.PathLike, cols: dict, units: dict | None = None,
                  descriptions: dict | None = None) -> str | os.PathLike:
    """Write columns of numbers to a Parquet file, atomically; each column's
    unit and description go into its field's metadata (keys ``unit`` and
    ``description``), where ``pyarrow.parquet.read_schema(path).field(name).metadata``
    reads them back.

    Parameters
    ----------
    path : str or os.PathLike
    cols : dict
        Name -> 1-D array, all of one length.
    units, descriptions : dict, optional
        Name -> text.

    Returns
    -------
    str or os.PathLike
        ``path``.

    Raises
    ------
    MissingDependencyError
        pyarrow is not installed (:func:`require_parquet`).
    ParameterError
        Columns of different lengths.
    """
    require_parquet("write_parquet")
    import pyarrow as pa
    import pyarrow.parquet as pq
    arrays = {k: np.asarray(v, dtype=float).reshape(-1) for k, v in cols.items()}
    lengths = {k: v.size for k, v in arrays.items()}
    if len(set(lengths.values())) > 1:
        raise ParameterError(f"write_parquet: columns of different lengths {lengths}; "
                             f"expected one length")
    units, descriptions = dict(units or {}), dict(descriptions or {})
    fields = []
    for name in arrays:
        meta = {k: v for k, v in (("unit", units.get(name)),
                                  ("description", descriptions.get(name))) if v}
        fields.append(pa.field(name, pa.float64(), metadata=meta or None))
    table = pa.Table.from_arrays([pa.array(v) for v in arrays.values()],
                                 schema=pa.schema(fields))
    # Written to an Arrow buffer (a NativeFile, what write_table takes), then
    # through the atomic writer.
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    with atomic_write(path, "wb") as fh:
        fh.write(sink.getvalue().to_pybytes())
    return path
