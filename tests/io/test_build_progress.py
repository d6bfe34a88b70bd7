"""A cold build reports its stages on standard error (without tqdm), a warm
one says nothing; each cross-section of a case writes to its own folder."""

import io
import re

import pytest

from bondgraph.cache.build import cached_build
from bondgraph.progress import build_stages, stage
from bondgraph_models.demo import msd

STAGES = ["graph", "derivation", "code generation", "compilation"]


def _lines(text, label):
    lines = text.splitlines()
    assert all(line.startswith(f"{label}: ") for line in lines), lines
    return [line[len(label) + 2:] for line in lines]


def test_a_cold_build_reports_each_stage_with_its_time_and_a_warm_one_nothing(tmp_path):
    out = io.StringIO()
    with build_stages("msd", progress=True, stream=out):
        got = cached_build(msd, {"k": 3.0}, backend="compiled", cache_root=tmp_path,
                           name="test_build_progress.msd")
        # The build's own end closes its last stage, not the end of the block
        # (a case then simulates and plots inside it).
        assert out.getvalue().splitlines()[-1].startswith("msd: built in ")
        stage("simulation is no build stage")
    assert not got.from_cache
    lines = _lines(out.getvalue(), "msd")[:-2]
    starts = [re.fullmatch(r"(.+) \.\.\. \((\d+\.\d) s so far\)", line) for line in lines[:-1]]
    assert [m.group(1) for m in starts] == STAGES
    so_far = [float(m.group(2)) for m in starts]
    assert so_far == sorted(so_far)
    end = re.fullmatch(r"built in (\d+\.\d) s \((.+)\)", lines[-1])
    total = float(end.group(1))
    parts = dict(re.fullmatch(r"(.+) (\d+\.\d) s", p).groups() for p in end.group(2).split(", "))
    assert list(parts) == STAGES
    # Each stage ends where the next starts: the parts add up to the total
    # (each rounded to 0.1 s), and none starts before the last one's start.
    assert abs(sum(float(v) for v in parts.values()) - total) <= 0.25
    assert so_far[-1] <= total
    warm = io.StringIO()
    with build_stages("msd", progress=True, stream=warm):
        again = cached_build(msd, {"k": 3.0}, backend="compiled", cache_root=tmp_path,
                             name="test_build_progress.msd")
    assert again.from_cache and warm.getvalue() == ""


def test_stages_are_silent_off_a_terminal_unless_asked(capsys):
    with build_stages("msd", progress=None):
        cached_build(msd, {"k": 5.0}, backend="numpy", use_cache=False)
    with build_stages("msd", progress=False):
        cached_build(msd, {"k": 5.0}, backend="numpy", use_cache=False)
    assert capsys.readouterr().err == ""


def test_each_cross_section_has_its_own_default_folder():
    from bondgraph_models import case1, case2, case3
    assert case1.default_out() == "out/case1"
    assert case1.default_out("paper") == "out/case1-paper"
    assert case2.default_out(cross_section="paper", setpoints=(5.0,)) == "out/case2-paper"
    assert case3.default_out(0.01) == "out/case3-e0.01"


@pytest.fixture
def fake_case1_run(monkeypatch):
    import bondgraph_models.case1 as case1
    seen = {}

    def run(out_dir=None, t_end=20.0, cross_section="ring", method=None, backend="auto",
            **options):
        seen.update(out_dir=out_dir, cross_section=cross_section)
        return {"done": True}
    monkeypatch.setattr(case1, "run", run)
    monkeypatch.setattr(case1, "format_summary", lambda s: "summary")
    return case1, seen


def test_bondgraph_run_and_python_m_write_the_paper_section_to_its_own_folder(
        fake_case1_run, capsys):
    from bondgraph.cli import main
    case1, seen = fake_case1_run
    assert main(["run", "case1", "--set", "cross_section=paper"]) == 0
    assert seen == {"out_dir": "out/case1-paper", "cross_section": "paper"}
    assert "results in out/case1-paper" in capsys.readouterr().out
    assert main(["run", "case1", "--out", "elsewhere"]) == 0
    assert seen["out_dir"] == "elsewhere"
    assert case1.main(["--cross-section", "paper"]) == 0
    assert seen == {"out_dir": "out/case1-paper", "cross_section": "paper"}
    assert case1.main([]) == 0
    assert seen == {"out_dir": "out/case1", "cross_section": "ring"}
