"""A study's plots read what the model's names mean, with units: from the
model's declared table, or --label; and a progress bar asked for without
tqdm is refused before the study's folder exists."""

import sys

import pytest

from bondgraph.cli import main
from bondgraph.sweep import load_sweep
from bondgraph.sweep.plots import plot_curve, plot_histogram, plot_map

MSD = ["sweep", "bondgraph_models.demo:msd", "--metric", "final:q_spring", "--set", "t_end=5",
       "--set", "points=11", "--jobs", "1"]


def test_study_labels_come_from_the_model_and_label_overrides_them(tmp_path, capsys):
    out = tmp_path / "study"
    status = main([*MSD, "--grid", "R_damper=0.2:1.0:3", "--grid", "e_F=1,2",
                   "--label", "e_F=push [N]", "--no-plots", "--out", str(out)])
    assert status == 0, capsys.readouterr().err
    capsys.readouterr()
    res = load_sweep(out)
    assert res.labels == {"R_damper": "damping [N s/m]", "e_F": "push [N]",
                          "final_q_spring": "final spring extension [m]"}
    fig = plot_map(res, "final_q_spring")
    ax, bar = fig.axes
    assert (ax.get_xlabel(), ax.get_ylabel(), bar.get_ylabel()) == \
        ("damping [N s/m]", "push [N]", "final spring extension [m]")
    assert ax.get_title() == "final spring extension over damping × push"
    # A caller's labels win over the study's.
    fig = plot_curve(res, "final_q_spring", x="R_damper", labels={"R_damper": "b [N s/m]"})
    assert fig.axes[0].get_xlabel() == "b [N s/m]"
    assert fig.axes[0].get_ylabel() == "final spring extension [m]"
    assert plot_histogram(res, "final_q_spring").axes[0].get_xlabel() == \
        "final spring extension [m]"
    # Its repr is a summary: the design's shape and ranges, not the arrays.
    v = res["final_q_spring"]
    assert repr(res) == (f"SweepResult(6 points (3 x 2) over R_damper 0.2 .. 1, e_F 1 .. 2; "
                         f"metrics final_q_spring {v.min():.4g} .. {v.max():.4g}; 6 done, "
                         f"0 failed; in {str(out)!r})")


@pytest.mark.parametrize("label, match", [
    ("R_dumper=b [N s/m]", "label R_dumper='b [N s/m]': expected a swept name or a metric"),
    ("R_damper", "--label 'R_damper': expected NAME=TEXT"),
    ("R_damper=", "--label 'R_damper=': expected NAME=TEXT"),
])
def test_a_bad_label_is_refused_before_any_work(tmp_path, capsys, label, match):
    out = tmp_path / "bad"
    status = main([*MSD, "--grid", "R_damper=0.2:1.0:3", "--label", label, "--out", str(out)])
    assert status == 2 and match in capsys.readouterr().err
    assert not out.exists()


def test_progress_without_tqdm_is_refused_before_the_folder_is_made(tmp_path, capsys,
                                                                    monkeypatch):
    # None in sys.modules makes the import fail, as on a machine without tqdm.
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    out = tmp_path / "study"
    status = main([*MSD, "--grid", "R_damper=0.2:1.0:3", "--progress", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 1 and 'pip install -e ".[progress]"' in err and "tqdm" in err
    assert not out.exists()


def test_the_drill_string_cases_label_the_set_point_in_their_own_units():
    from bondgraph import metadata
    from bondgraph.sweep.metrics import parse_metric
    case1, drilling = metadata.for_spec("case1"), metadata.for_spec("drilling")
    assert metadata.label("c_drive.setpoint", case1) == "top-drive set-point [rad/s]"
    # The drilling case's option is in rpm, its parameter in rad/s.
    assert metadata.label("rpm", drilling) == "top-drive set-point [rpm]"
    assert metadata.label("c_drive.setpoint", drilling) == "top-drive set-point [rad/s]"
    assert metadata.label("wob", drilling) == "weight on bit [N]"
    assert metadata.label("R_string.bottom_damping", case1) == "bottom damping R_f [N m s/rad]"
    metric = parse_metric("final:q_string.ds.qpsi1")
    assert metadata.metric_label(metric, case1) == \
        "final torsional modal coordinate qpsi1 (its twist at the bit) [rad]"
    assert metadata.metric_label(parse_metric("ptp:f_string.ds.theta"), case1) == \
        "peak-to-peak rotary speed of the top [rad/s]"
