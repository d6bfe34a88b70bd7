"""The drilling time series as Parquet (the 'parquet' extra): units and
descriptions in the column metadata; without pyarrow a clear refusal naming
the extra, before anything runs or is written."""

import sys

import numpy as np
import pytest

from bondgraph.exceptions import MissingDependencyError, ParameterError
from bondgraph.results import require_parquet, write_parquet


@pytest.fixture
def no_pyarrow(monkeypatch):
    # None in sys.modules makes the import fail, as on a machine without it.
    for name in ("pyarrow", "pyarrow.parquet"):
        monkeypatch.setitem(sys.modules, name, None)


def test_without_pyarrow_the_run_is_refused_before_anything_happens(no_pyarrow, tmp_path,
                                                                    capsys):
    from bondgraph.cli import main
    out = tmp_path / "drilling"
    status = main(["run", "drilling", "--format", "parquet", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 1, err
    assert "needs pyarrow" in err and 'pip install -e ".[parquet]"' in err
    assert not out.exists()
    with pytest.raises(MissingDependencyError, match=r"write_parquet needs pyarrow"):
        write_parquet(tmp_path / "x.parquet", {"t": [0.0, 1.0]})
    assert not (tmp_path / "x.parquet").exists()
    with pytest.raises(MissingDependencyError, match=r"'parquet' extra"):
        require_parquet()


def test_an_unknown_format_is_refused_by_name(tmp_path, capsys):
    from bondgraph.cli import main
    from bondgraph_models.drilling import run
    with pytest.raises(ParameterError, match=r"timeseries_format='xml'; expected 'csv' or "
                                             r"'parquet'"):
        run(str(tmp_path / "d"), timeseries_format="xml")
    assert not (tmp_path / "d").exists()
    with pytest.raises(SystemExit) as stop:
        main(["run", "drilling", "--format", "xml"])
    assert stop.value.code == 2 and "invalid choice: 'xml'" in capsys.readouterr().err


def test_parquet_columns_keep_their_units_and_descriptions(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    t = np.linspace(0.0, 1.0, 5)
    path = tmp_path / "s.parquet"
    write_parquet(path, {"time": t, "bit_speed": 60 * t}, units={"time": "s", "bit_speed": "rpm"},
                  descriptions={"bit_speed": "bit rotary speed"})
    schema = pq.read_schema(path)
    assert schema.field("bit_speed").metadata == {b"unit": b"rpm",
                                                   b"description": b"bit rotary speed"}
    assert schema.field("time").metadata == {b"unit": b"s"}
    table = pq.read_table(path)
    np.testing.assert_array_equal(table.column("bit_speed").to_numpy(), 60 * t)
    with pytest.raises(ParameterError, match="columns of different lengths"):
        write_parquet(path, {"a": [1.0], "b": [1.0, 2.0]})


@pytest.mark.slow
def test_drilling_run_writes_the_csvs_numbers_with_units(tmp_path, capsys):
    pq = pytest.importorskip("pyarrow.parquet")
    from bondgraph.cli import main
    from bondgraph_models.drilling.run import TIMESERIES
    for fmt in ("csv", "parquet"):
        assert main(["run", "drilling", "--format", fmt, "--set", "t_end=2",
                     "--out", str(tmp_path / fmt)]) == 0
    capsys.readouterr()
    csv = np.genfromtxt(tmp_path / "csv" / "timeseries.csv", delimiter=",", skip_header=2)
    path = tmp_path / "parquet" / "timeseries.parquet"
    schema, table = pq.read_schema(path), pq.read_table(path)
    for k, (name, unit, what) in enumerate(TIMESERIES):
        assert schema.field(name).metadata == {b"unit": unit.encode(),
                                               b"description": what.encode()}
        # The CSV keeps 10 significant digits.
        np.testing.assert_allclose(table.column(name).to_numpy(), csv[:, k], rtol=1e-9,
                                   atol=1e-12)
