"""Tuning SoftTorque and impedance matching for the stability margin of steady
drilling (bondgraph_models.tuning): the tuned margin is at least the rule's,
and it is what the eigenvalues of the linearised model say, computed here
directly (the drilling model linearised about steady drilling, all its
eigenvalues, the torsional ones picked by their eigenvectors)."""

import numpy as np
import pytest

from bondgraph.analysis.linearize import linearize
from bondgraph.exceptions import ParameterError
from bondgraph_models import drilling, stick_slip
from bondgraph_models.tuning import FREE_GAINS, stability_margin, tune_for_margin

TORSION_ONLY = dict(n_x=0, n_y=0)


@pytest.fixture(scope="module")
def models():
    return {k: drilling.load(controller=k, **TORSION_ONLY) for k in FREE_GAINS}


def direct_damping(model, rpm, params):
    """The least damping ratio of the torsional eigenvalues at ``rpm``: every
    eigenvalue of the linearised sliding equations, kept when more than half
    its eigenvector's weight is in the twist, spin and drive states."""
    case, eqs, num = model
    op = stick_slip.steady_drilling(case, eqs, num, rpm, params)
    A = linearize(stick_slip._sliding(eqs), x0=op, outputs=()).A
    vals, vecs = np.linalg.eig(A)
    names = eqs.state_names
    tors = [i for i, n in enumerate(names)
            if "qpsi" in n or n.endswith("ds.theta") or n.startswith(("x_drive", "p_drive"))]
    weight = np.abs(vecs) ** 2
    share = weight[tors].sum(axis=0) / weight.sum(axis=0)
    keep = (share > 0.5) & (np.abs(vals) > 1e-9 * np.abs(vals).max())
    return float(np.min(-vals[keep].real / np.abs(vals[keep])))


@pytest.mark.parametrize("kind", sorted(FREE_GAINS))
def test_the_tuned_margin_is_at_least_the_rules_and_is_the_eigenvalues(models, kind):
    res = tune_for_margin(kind, (35.0, 100.0), points=2, maxiter=12, model=models[kind])
    assert res.margin >= res.default_margin
    assert res.evaluations <= 60
    p = {FREE_GAINS[kind][n]: v for n, v in res.gains.items()}
    direct = min(direct_damping(models[kind], rpm, p) for rpm in res.rpms)
    assert res.margin == pytest.approx(direct, abs=1e-9)
    rule = min(direct_damping(models[kind], rpm, {}) for rpm in res.rpms)
    assert res.default_margin == pytest.approx(rule, abs=1e-9)
    # The tuned controller carries the gains found.
    assert all(getattr(res.controller, n) == pytest.approx(v) for n, v in res.gains.items())


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(FREE_GAINS))
def test_a_model_built_with_the_tuned_controller_has_the_margin_found(models, kind):
    """The gains as build values (a new model), not as parameters: the margin
    is the same, so the gains map onto the right parameters. Measured with
    four set-points over 35-100 rpm: SoftTorque 0.242 -> 0.399 (zeta_f at
    its bound 8), impedance matching 0.266 -> 0.367."""
    res = tune_for_margin(kind, (35.0, 100.0), points=4, model=models[kind])
    built = drilling.load(controller=res.controller, **TORSION_ONLY)
    direct = stability_margin(*built, res.rpms)
    assert direct["margin"] == pytest.approx(res.margin, abs=1e-9)
    assert res.margin > res.default_margin + 0.05


@pytest.mark.parametrize("call,match", [
    (lambda: tune_for_margin("pi"), r"kind='pi'; expected one of \['impedance', 'softtorque'\]"),
    (lambda: tune_for_margin("impedance", (60.0, 40.0)), r"rpm_range=\(60.0, 40.0\)"),
    (lambda: tune_for_margin("impedance", points=0), r"points=0"),
    (lambda: tune_for_margin("impedance", spread=1.0), r"spread=1.0; expected a factor > 1"),
])
def test_bad_tuning_requests_are_refused_by_name(call, match):
    with pytest.raises(ParameterError, match=match):
        call()


def test_margin_of_bad_set_points_is_refused(models):
    with pytest.raises(ParameterError, match=r"rpms=\[-5.0\]; expected set-points > 0"):
        stability_margin(*models["impedance"], [-5.0])
