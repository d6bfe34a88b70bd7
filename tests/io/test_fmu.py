"""FMI 2.0 FMUs run by FMPy agree with the library's own simulation (FMI 3.0:
test_fmu3.py; the algebraic loop with an input here runs in both versions)."""

import os
import zipfile

import numpy as np
import pytest

from bondgraph import derive_equations, simulate
from bondgraph.exceptions import ExportError
from bondgraph.export.fmu import export_fmu
from bondgraph_models.demo import dc_motor, msd

fmpy = pytest.importorskip("fmpy")
from fmpy.validation import validate_fmu  # noqa: E402
from fmu_runs import TIGHT, agree_with_native, assert_agree, run_fmu  # noqa: E402


@pytest.fixture(scope="module")
def msd_fmu(tmp_path_factory):
    eqs = derive_equations(msd())
    path = str(tmp_path_factory.mktemp("fmu") / "msd.fmu")
    export_fmu(eqs, path, kind="both")
    return eqs, path


def test_fmu_layout_and_validation(msd_fmu):
    eqs, path = msd_fmu
    assert validate_fmu(path) == []
    with zipfile.ZipFile(path) as zf:
        names = zf.namelist()
        xml = zf.read("modelDescription.xml").decode()
    assert "modelDescription.xml" in names and "sources/msd.c" in names
    assert any(n.startswith("binaries/") and n.endswith("/msd.so") for n in names)
    md = fmpy.read_model_description(path)
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["C_spring"].causality == "parameter"
    assert by_name["C_spring"].variability == "tunable"
    assert float(by_name["C_spring"].start) == 0.25
    assert by_name["der(q_spring)"].derivative is by_name["q_spring"]
    assert by_name["x"].causality == "output" and by_name["H"].causality == "output"
    assert md.modelExchange is not None and md.coSimulation is not None
    assert 'variableNamingConvention="flat"' in xml


@pytest.mark.parametrize("kind", ["CoSimulation", "ModelExchange"])
def test_msd_matches_native_and_parameters_act(msd_fmu, kind):
    eqs, path = msd_fmu
    names = ["p_mass", "q_spring", "x", "H"]
    for params in ({}, {"C_spring": 0.5, "R_damper": 1.3}):
        r = agree_with_native(path, kind, eqs, 5.0, names, params)
    # The parameters change the result (static deflection F c).
    assert abs(r["q_spring"][-1] - 0.5) < 0.05


def test_dc_motor_matches_native(tmp_path):
    eqs = derive_equations(dc_motor())
    path = str(tmp_path / "motor.fmu")
    export_fmu(eqs, path, kind="both", units={"omega": "rad/s", "current": "A"})
    assert validate_fmu(path) == []
    names = ["p_La", "p_J", "omega", "current"]
    for kind in ("CoSimulation", "ModelExchange"):
        for params in ({}, {"e_V": 6.0}):
            agree_with_native(path, kind, eqs, 2.0, names, params)
    # Halving the voltage halves the speed (the motor is linear).
    r12 = run_fmu(path, "CoSimulation", 2.0, ["omega"])
    r6 = run_fmu(path, "CoSimulation", 2.0, ["omega"], start_values={"e_V": 6.0})
    np.testing.assert_allclose(r6["omega"][1:], 0.5 * r12["omega"][1:], rtol=1e-6)


def test_case1_matches_native(tmp_path, tmp_path_factory):
    from bondgraph_models.drillstring import load
    # The session's private model cache (the numeric and analysis tests use it too).
    cache = tmp_path_factory.getbasetemp() / "bondgraph-cache"
    case, eqs, num = load(cache_root=str(cache))
    path = str(tmp_path / "case1.fmu")
    info = export_fmu(eqs, path, kind="both")
    assert validate_fmu(path) == []
    t_end = 0.1
    names = list(eqs.state_names)
    # One kind with the defaults, the other with a parameter set through FMPy.
    for kind, params in (("CoSimulation", {}),
                         ("ModelExchange", {"R_string.bottom_damping": 200.0})):
        r = run_fmu(path, kind, t_end, names + ["H"], start_values=params, dt=0.01)
        res = simulate(num, (0.0, t_end), t_eval=r["time"], params=params,
                       rtol=TIGHT, atol=1e-12)
        moving = [n for n in names if np.max(np.abs(res[n])) > 1e-12]
        assert len(moving) > 10
        assert_agree(res, r, moving + ["H"])
        still = [n for n in names if n not in moving]
        assert np.max(np.abs([r[n] for n in still])) < 1e-9 if still else True
    assert info.build_time > 0


def test_unwritable_path_and_failed_build_leave_nothing(tmp_path):
    eqs = derive_equations(msd())
    blocker = tmp_path / "file.txt"
    blocker.write_text("not a directory")
    with pytest.raises(ExportError, match="is not a directory"):
        export_fmu(eqs, str(blocker / "msd.fmu"))
    target = tmp_path / "msd.fmu"
    target.write_bytes(b"previous")
    with pytest.raises(ExportError, match="compiling the generated C code failed"):
        export_fmu(eqs, str(target), cc="false")
    assert target.read_bytes() == b"previous"
    assert sorted(os.listdir(tmp_path)) == ["file.txt", "msd.fmu"]


def test_cli_writes_a_valid_fmu(cli, tmp_path):
    out = tmp_path / "msd_me.fmu"
    proc = cli("fmu", "bondgraph_models.demo:msd", "-o", str(out), "--kind", "me")
    assert proc.returncode == 0, proc.stderr
    assert "Model Exchange" in proc.stdout
    assert validate_fmu(str(out)) == []
    md = fmpy.read_model_description(str(out))
    assert md.modelExchange is not None and md.coSimulation is None
    bad = cli("fmu", "bondgraph_models.demo:msd", "-o", str(tmp_path / "x.txt"))
    assert bad.returncode == 2 and "ending in .fmu" in bad.stderr


@pytest.mark.parametrize("fmi_version", ["2.0", "3.0"])
def test_algebraic_loop_model_with_an_input(tmp_path, fmi_version):
    # The nonlinear loop (tests/core/test_errors.py): Newton on the algebraic
    # unknowns inside the FMU, warm-started from the previous call.
    from bondgraph import C, BondGraph, Input, One, R, Se, Zero
    law = lambda f: f**3 + f  # noqa: E731
    bg = BondGraph("nl")
    bg.add(Se("src", Input("e")), One("j"), R("R1", law=law), R("R2", law=law), Zero("z"),
           C("cap", 0.5))
    for a, b in (("src", "j"), ("j", "R1"), ("j", "R2"), ("j", "z"), ("z", "cap")):
        bg.connect(a, b)
    eqs = derive_equations(bg)
    assert eqs.algebraic
    path = str(tmp_path / "nl.fmu")
    export_fmu(eqs, path, kind="both", outputs=["f_R1", "H"], fmi_version=fmi_version)
    assert validate_fmu(path) == []
    for kind in ("CoSimulation", "ModelExchange"):
        r = run_fmu(path, kind, 3.0, ["q_cap", "f_R1"], start_values={"e": 2.0})
        res = simulate(eqs, (0.0, 3.0), t_eval=r["time"], inputs={"e": 2.0}, rtol=TIGHT,
                       atol=1e-12)
        assert_agree(res, r, ["q_cap", "f_R1"])


GENERIC = {"state", "parameter", "input", "output"}


def test_cli_fmu_carries_the_units_and_descriptions_the_model_declares(tmp_path, capsys):
    from bondgraph.cli import main
    out = tmp_path / "msd.fmu"
    assert main(["fmu", "bondgraph_models.demo:msd", "-o", str(out), "--kind", "cs"]) == 0
    capsys.readouterr()
    assert validate_fmu(str(out)) == []
    md = fmpy.read_model_description(str(out))
    units = {v.name: v.unit for v in md.modelVariables}
    assert units == {"p_mass": "kg m/s", "q_spring": "m", "der(p_mass)": "kg m/s^2",
                     "der(q_spring)": "m/s", "C_spring": "m/N", "I_mass": "kg",
                     "R_damper": "N s/m", "e_F": "N", "x": "m", "H": "J"}
    assert {u.name for u in md.unitDefinitions} == set(units.values())
    text = {v.name: v.description for v in md.modelVariables}
    assert text["C_spring"] == "spring compliance 1/k" and text["e_F"] == "force on the mass"
    assert text["der(q_spring)"] == "time derivative of q_spring"
    assert not GENERIC & set(text.values())


def test_undeclared_models_are_described_by_their_elements(tmp_path):
    # No table: the graph says what each name is, and gives no unit.
    from bondgraph import C, BondGraph, I, One, Se
    bg = BondGraph("plain")
    bg.add(Se("push", 2.0), One("v"), I("block", 3.0), C("coil", 0.5))
    for a, b in (("push", "v"), ("v", "block"), ("v", "coil")):
        bg.connect(a, b)
    bg.output("stretch", bg["coil"].state)
    path = str(tmp_path / "plain.fmu")
    export_fmu(bg, path, kind="me")
    md = fmpy.read_model_description(path)
    text = {v.name: v.description for v in md.modelVariables}
    assert text == {"p_block": "momentum of I:block", "q_coil": "displacement of C:coil",
                    "der(p_block)": "time derivative of p_block",
                    "der(q_coil)": "time derivative of q_coil",
                    "C_coil": "compliance of C:coil", "I_block": "inertance of I:block",
                    "e_push": "effort of Se:push", "stretch": "output: q_coil",
                    "H": "stored energy"}
    assert all(v.unit is None for v in md.modelVariables) and not md.unitDefinitions


@pytest.mark.slow
def test_cli_case1_fmu_has_a_unit_and_a_description_for_every_variable(tmp_path, capsys):
    from bondgraph.cli import main
    out = tmp_path / "case1.fmu"
    assert main(["fmu", "case1", "-o", str(out), "--kind", "cs"]) == 0
    capsys.readouterr()
    md = fmpy.read_model_description(str(out))
    missing = [v.name for v in md.modelVariables if not v.unit]
    assert missing == [] and len(md.modelVariables) == 110
    by = {v.name: v for v in md.modelVariables}
    assert (by["c_drive.setpoint"].unit, by["c_drive.setpoint"].description) == \
        ("rad/s", "top-drive set-point")
    assert by["q_string.ds.qpsi1"].unit == "rad" and by["p_string.ds.theta"].unit == "N m s"
    assert by["der(q_string.ds.qx2)"].unit == "m/s"
    assert by["R_string.bottom_damping"].description == "bottom damping R_f"
    assert not GENERIC & {v.description for v in md.modelVariables}
