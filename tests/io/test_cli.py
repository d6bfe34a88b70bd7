"""The command line, through a subprocess, on small models and (if present) case1."""

import json
import os
import subprocess
import sys

import pytest

from bondgraph.cli import main
from bondgraph.export.json_model import save
from models.demo import msd

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HAS_CASE1 = os.path.exists(os.path.join(ROOT, "models", "case1.py"))


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("model") / "msd.json"
    save(msd(), path)
    return str(path)


def call(argv, capsys):
    """Run the command line in this process (fast); returns (status, stdout, stderr)."""
    try:
        status = main(argv)
    except SystemExit as exc:
        status = exc.code
    out = capsys.readouterr()
    return status, out.out, out.err


def test_help_through_the_module(cli):
    res = cli("--help")
    assert res.returncode == 0
    assert "usage: bondgraph" in res.stdout


@pytest.mark.parametrize("command", [["run"], ["check"], ["equations"], ["draw"]])
def test_every_command_has_help(command, capsys):
    status, out, _ = call([*command, "--help"], capsys)
    assert status == 0
    assert f"usage: bondgraph {command[0]}" in out


@pytest.mark.parametrize("model", ["models.demo:msd", "FILE"])
def test_check_prints_the_report(model, model_file, cli, capsys):
    if model == "FILE":
        status, out, err = call(["check", model_file], capsys)
    else:
        res = cli("check", model)
        status, out, err = res.returncode, res.stdout, res.stderr
    assert status == 0, err
    assert "states (2): p_mass, q_spring" in out
    assert "derivative causality: none" in out
    assert "algebraic loops: none" in out
    assert "conflicts: none" in out


def test_check_exits_nonzero_on_a_conflict(cli):
    res = cli("check", "models.demo:conflict")
    assert res.returncode == 1
    assert "conflicts (1)" in res.stdout
    assert "'E1' and 'E2'" in res.stdout


@pytest.mark.parametrize("fmt, marker", [("latex", "\\begin{align*}"), ("python", "def rhs"),
                                         ("json", '"rhs"')])
def test_equations_formats(fmt, marker, model_file, capsys):
    status, out, err = call(["equations", model_file, "--format", fmt], capsys)
    assert status == 0, err
    assert marker in out


def test_equations_through_the_module(model_file, cli):
    res = cli("equations", model_file)
    assert res.returncode == 0, res.stderr
    assert "\\dot" in res.stdout and "q_{spring}" in res.stdout


def test_equations_json_content(capsys):
    status, out, _ = call(["equations", "models.demo:msd", "-f", "json"], capsys)
    assert status == 0
    doc = json.loads(out)
    assert doc["states"] == ["p_mass", "q_spring"]
    assert doc["inputs"] == []
    assert doc["parameters"] == {"C_spring": 0.25, "I_mass": 1.0, "R_damper": 0.5,
                                 "e_F": 1.0}
    assert doc["rhs"] == ["e_F - R_damper*p_mass/I_mass - q_spring/C_spring",
                          "p_mass/I_mass"]


def test_equations_c_uses_the_c_exporter_or_says_it_is_missing(cli):
    res = cli("equations", "models.demo:msd", "-f", "c")
    try:
        import bondgraph.export.c  # noqa: F401
    except ModuleNotFoundError:
        assert res.returncode == 1
        assert "C exporter" in res.stderr
    else:
        assert res.returncode == 0, res.stderr
        assert res.stdout.strip()


def test_equations_c_to_a_file_writes_source_and_header(tmp_path, capsys):
    pytest.importorskip("bondgraph.export.c")
    status, _, err = call(["equations", "models.demo:msd", "-f", "c", "-o",
                           str(tmp_path / "msd.c")], capsys)
    assert status == 0, err
    assert (tmp_path / "msd.c").read_text().strip()
    assert (tmp_path / "msd.h").read_text().strip()


def test_equations_to_a_file(tmp_path, capsys):
    out = tmp_path / "eqs.tex"
    status, _, err = call(["equations", "models.demo:msd", "-o", str(out)], capsys)
    assert status == 0, err
    text = out.read_text()
    assert "\\dot" in text and "p_{mass}" in text


@pytest.mark.parametrize("ext", ["svg", "png"])
def test_draw(ext, tmp_path, model_file, cli):
    out = tmp_path / f"g.{ext}"
    if ext == "svg":
        res = cli("draw", model_file, "-o", str(out))
        assert res.returncode == 0, res.stderr
    else:
        assert main(["draw", model_file, "-o", str(out)]) == 0
    data = out.read_bytes()
    assert data.startswith(b"<svg" if ext == "svg" else b"\x89PNG")


def test_draw_expanded_hierarchy(tmp_path, capsys):
    out = tmp_path / "linked.svg"
    status, _, err = call(["draw", "models.demo:linked", "--expand", "-o", str(out)], capsys)
    assert status == 0, err
    assert "first.mass" in out.read_text()


def test_run_a_factory_writes_csv_and_plot(tmp_path, cli):
    res = cli("run", "models.demo:msd", "--out", str(tmp_path), "--set", "t_end=1",
                  "--set", "points=11", "--set", "I_mass=2")
    assert res.returncode == 0, res.stderr
    assert "p_mass at t = 1" in res.stdout
    lines = (tmp_path / "states.csv").read_text().splitlines()
    assert lines[0] == "t,p_mass,q_spring,H"
    assert len(lines) == 12
    assert (tmp_path / "states.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize("args", [
    ["frobnicate"],
    ["run"],
    ["check", "models.demo:msd", "--no-such-option"],
    ["equations", "models.demo:msd", "--format", "fortran"],
    ["draw", "models.demo:msd", "-o", "g.txt"],
    ["draw", "models.demo:msd"],
    ["run", "models.demo:msd", "--set", "no_equals_sign"],
    ["run", "models.demo:msd", "--set", "t_end=-1"],
    ["run", "models.demo:msd", "--set", "unknown_name=3"],
    ["check", "models.demo:msd", "--set", "unknown_option=3"],
])
def test_bad_arguments_exit_2_with_one_line(args, capsys):
    status, out, err = call(args, capsys)
    assert status == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "error:" in lines[0]


def test_bad_arguments_through_the_module(cli):
    res = cli("equations", "models.demo:msd", "--format", "fortran")
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "invalid choice: 'fortran'" in res.stderr


@pytest.mark.parametrize("model, message", [
    ("no_such_file.json", "does not exist"),
    ("no_such_case", "is not a file, a registered case"),
    ("models.demo:no_such_factory", "has no 'no_such_factory'"),
    ("no_such_module:f", "cannot import module"),
])
def test_a_missing_model_is_one_line_and_nonzero(model, message, capsys):
    status, _, err = call(["check", model], capsys)
    assert status == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]
    assert "Traceback" not in err


def test_debug_shows_the_traceback(cli):
    res = cli("check", "no_such_file.json", "--debug")
    assert res.returncode == 1
    assert "Traceback" in res.stderr


def test_a_bad_model_file_names_the_entry(tmp_path, cli):
    path = tmp_path / "bad.json"
    doc = json.loads(open(save(msd(), tmp_path / "ok.json")).read())
    doc["elements"][2]["m"] = "__import__('os').system('echo hacked')"
    path.write_text(json.dumps(doc))
    res = cli("equations", str(path))
    assert res.returncode == 1
    assert "element 'mass' (I), field 'm'" in res.stderr
    assert "hacked" not in res.stdout


@pytest.mark.skipif(not HAS_CASE1, reason="models/case1.py not written yet")
def test_case1_short_run_and_check(tmp_path):
    # The two commands run concurrently: each builds the 18-DOF model (seconds).
    env = dict(os.environ, PYTHONPATH=ROOT, MPLBACKEND="Agg")
    commands = {"run": ["run", "case1", "--set", "t_end=0.5", "--out", str(tmp_path / "run")],
                "check": ["check", "case1"]}
    procs = {k: subprocess.Popen([sys.executable, "-m", "bondgraph", *argv], cwd=ROOT, env=env,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for k, argv in commands.items()}
    results = {k: (p.communicate(timeout=300), p.returncode) for k, p in procs.items()}
    for k, ((out, err), status) in results.items():
        assert status == 0, (k, err)
    assert os.listdir(tmp_path / "run")
    assert "states (" in results["check"][0][0]
