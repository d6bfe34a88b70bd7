"""A well file's trajectory reaches the dynamics: the drilling case's
``along_hole`` is the soft-string state of drilling on bottom (note W6), and
a run on a well file carries the torque and drag in its summary."""

import json
import os

import numpy as np
import pytest

from bondgraph_components.drillstring.along_hole import as_along_hole
from bondgraph_components.wells.torque_drag import torque_and_drag
from bondgraph_components.wells.wellfile import read_well
from bondgraph_models.drilling.well import along_hole_of, well_options

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WELLS = os.path.join(ROOT, "examples", "wells")


def test_a_vertical_well_keeps_the_vertical_model():
    w, o = well_options(os.path.join(WELLS, "vertical.yaml"))
    assert along_hole_of(w) is None and o["along_hole"] is None


def test_the_deviated_well_gives_its_soft_string_side_force_and_inclination():
    w = read_well(os.path.join(WELLS, "deviated.yaml"))
    wob = 80e3
    path = as_along_hole(along_hole_of(w, wob))
    td = torque_and_drag(w.trajectory(), w.layout(), w.hole_sections(), "rotate_on_bottom",
                         wob=wob)
    L = td.md[-1]
    # The same wall load: the integral of the steps is the elements' sum.
    lengths = np.diff(td.md)
    np.testing.assert_allclose(path.integral(0.0, L, "side_force"),
                               np.sum(td.side_force * lengths), rtol=1e-12)
    np.testing.assert_allclose(path.integral(0.0, L, "side_force", "friction"),
                               np.sum(td.side_force * td.friction * lengths), rtol=1e-12)
    # The inclination at the nodes is the trajectory's: 60 deg at the bit,
    # vertical above the kick-off.
    np.testing.assert_allclose(path.inclination[-1], np.radians(60.0), atol=1e-9)
    assert path.inclination[0] == 0.0


def test_an_override_of_along_hole_wins():
    _, o = well_options(os.path.join(WELLS, "deviated.yaml"), along_hole=None)
    assert o["along_hole"] is None


@pytest.mark.slow
def test_the_deviated_well_runs_and_reports_its_torque_and_drag(tmp_path, capsys):
    from bondgraph.cli import main
    out = tmp_path / "dv"
    assert main(["run", "drilling", "--well", os.path.join(WELLS, "deviated.yaml"),
                 "--set", "t_end=10", "--out", str(out)]) in (0, None)
    s = json.loads((out / "summary.json").read_text())
    ops = s["torque_drag"]["operations"]
    assert set(ops) >= {"trip_in", "trip_out", "rotate_off_bottom", "rotate_on_bottom"}
    assert ops["trip_in"]["hook_load"] < ops["rotate_off_bottom"]["hook_load"] \
        < ops["trip_out"]["hook_load"]
    # The dynamics' wall friction torque is the soft-string one of the parts
    # that slide; the top-drive torque on bottom is near the soft-string surface
    # torque (bit torque of the run, friction along the string).
    assert s["along_hole"]["friction_torque"] > 0.5 * (ops["rotate_off_bottom"]
                                                       ["surface_torque"])
    for name in ("drag_chart.png", "profiles.png", "summary.json"):
        assert (out / "torque-drag" / name).stat().st_size > 0
    assert "torque and drag: hook load" in capsys.readouterr().out
