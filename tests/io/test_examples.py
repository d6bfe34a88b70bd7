"""Every gallery example of the core runs on its own, writing into --out (as
background jobs: each a fresh process, on the second core)."""

import os

import pytest

import background

ROOT = background.ROOT
EXAMPLES = ["mass_spring_damper", "dc_motor", "gear_train"]

for _name in EXAMPLES:
    _out = background.scratch(f"example-{_name}")
    background.job(f"example-{_name}", "test_examples.py",
                   [os.path.join(ROOT, "examples", f"{_name}.py"), "--out", _out], cwd=_out,
                   timeout=120)


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_runs(name):
    status, _, err = background.result(f"example-{name}")
    assert status == 0, err
    written = os.listdir(background.scratch(f"example-{name}"))
    assert any(f.endswith(".svg") for f in written)
    assert any(f.endswith(".csv") for f in written)
    assert any(f.endswith(".png") for f in written)

def _load_example(name):
    import importlib.util
    spec = importlib.util.spec_from_file_location(f"example_{name}",
                                                  os.path.join(ROOT, "examples", f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_pi_speed_loop_holds_the_set_point_under_load_and_has_the_designed_poles(tmp_path,
                                                                                capsys):
    import numpy as np

    from bondgraph import derive_equations
    from bondgraph.numeric import numeric_model
    ex = _load_example("dc_motor_pi")
    ex.main(["--out", str(tmp_path)])
    assert "final speed 10.0000 rad/s" in capsys.readouterr().out
    assert {"loop.svg", "states.csv", "speed.png"} <= set(os.listdir(tmp_path))
    # The loop is linear: the Jacobian of the generated right-hand side has the
    # roots of the hand-derived characteristic polynomial as eigenvalues.
    eqs = derive_equations(ex.build())
    assert eqs.state_names == ("p_La", "p_J", "x_pi")
    assert {"Kp_pi", "Ki_pi"} <= set(eqs.parameter_names)   # the gains: named parameters
    num = numeric_model(eqs)
    p, u = num.parameter_vector(), np.array([0.0, 0.0])
    order = [eqs.input_names.index(n) for n in ("omega_sp", "T_load")]
    A = np.empty((3, 3))
    for j in range(3):
        dx = np.zeros(3)
        dx[j] = 1.0
        A[:, j] = num.rhs(0.0, dx, u, p) - num.rhs(0.0, np.zeros(3), u, p)
    La, J, Ra, b, k = ex.LA, ex.J, ex.RA, ex.B, ex.K
    poly = [La * J, Ra * J + La * b, Ra * b + k * k + k * ex.KP, k * ex.KI]
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A).real), np.sort(np.roots(poly).real),
                               rtol=1e-9)
    # Steady state under a load torque: the set-point exactly, and the hand-derived
    # current, voltage and integral (the equilibrium of the generated equations).
    u = np.empty(2)
    u[order] = [10.0, 0.02]
    i, v, q = ex.steady_state(10.0, 0.02)
    x = np.array([La * i, J * 10.0, q])
    np.testing.assert_allclose(num.rhs(0.0, x, u, p), 0.0, atol=1e-12)


SCRIPTS = sorted(f[:-3] for f in os.listdir(os.path.join(ROOT, "examples"))
                 if f.endswith(".py") and not f.startswith("_"))


@pytest.mark.parametrize("name", SCRIPTS)
def test_example_help_gives_the_docstrings_whole_first_paragraph(name, capsys):
    import importlib
    ex = _load_example(name)
    # A wrapper of a case module (drillstring_case1) shows the case's own help.
    doc = (ex if ex.main.__module__ == ex.__name__
           else importlib.import_module(ex.main.__module__)).__doc__
    first = " ".join(doc.strip().split("\n\n")[0].split())
    assert first.endswith((".", ":", ")"))        # a paragraph ends a sentence
    with pytest.raises(SystemExit) as stop:
        ex.main(["--help"])
    assert stop.value.code == 0
    # argparse re-wraps the text: compare it with the whitespace folded.
    text = " ".join(capsys.readouterr().out.split())
    assert first in text, (first, text)
