"""The batched C loop gives, point for point, the numbers of the single-point
C path (bit for bit), with each point's own step control; failures stay local."""

import numpy as np
import pytest

from bondgraph.exceptions import ParameterError
from bondgraph.numeric import compiled as compiled_mod
from bondgraph.numeric import numeric_model
from bondgraph.numeric.batch import integrate_batch
from bondgraph.simulate import simulate
from numeric_models import cart_pendulum, msd

pytestmark = pytest.mark.skipif(compiled_mod.find_compiler() is None,
                                reason="no C compiler")


@pytest.fixture
def msd_model():
    return numeric_model(msd(), "compiled")        # compiled once, then from the cache


def _points(num, values):
    return np.array([num.parameter_vector(v) for v in values])


def test_batch_equals_single_point_path_bit_for_bit_with_swept_inputs(msd_model):
    num = msd_model
    rng = np.random.default_rng(7)
    m = 12
    params = [{"m": a, "k": b, "b": c} for a, b, c in
              zip(rng.uniform(0.5, 2, m), rng.uniform(1, 8, m), rng.uniform(0.05, 1.5, m))]
    P = _points(num, params)
    Y0 = np.column_stack([np.zeros(m), rng.uniform(-1, 1, m)])
    F = rng.uniform(-2, 2, m)                    # a constant input per point
    te = np.linspace(0, 8, 81)
    sol = integrate_batch(num, (0, 8), Y0, P, te, input_values=F[:, None],
                          inputs={"F": 0.0}, rtol=1e-7, atol=1e-10, threads=2)
    assert sol.success.all()
    steps = set()
    for k in range(m):
        ref = simulate(num, (0, 8), x0=Y0[k], inputs={"F": F[k]}, params=params[k],
                       t_eval=te, rtol=1e-7, atol=1e-10, solver="c")
        np.testing.assert_array_equal(sol.y[k], ref.x)
        assert sol.nfev[k] == ref.nfev and sol.nsteps[k] == ref.solver.nsteps
        steps.add(int(sol.nsteps[k]))
    assert len(steps) > 3                        # each point chose its own steps
    # and the numbers are right: m x'' + b x' + k x = F from x(0) = x0, at rest
    for k, par in enumerate(params):
        m_, k_, b_ = par["m"], par["k"], par["b"]
        a = b_ / (2 * m_)
        wd = np.sqrt(k_ / m_ - a * a)
        xs = F[k] / k_
        x = xs + (Y0[k, 1] - xs) * np.exp(-a * te) * (np.cos(wd * te) + a / wd *
                                                       np.sin(wd * te))
        np.testing.assert_allclose(sol.y[k, 1], x, atol=1e-5)


def test_batch_on_a_mass_matrix_model_matches_and_conserves_energy():
    num = numeric_model(cart_pendulum(), "compiled")
    m = 4
    Y0 = np.zeros((m, len(num.state_names)))
    Y0[:, num.state_names.index("q_cart.theta")] = np.linspace(0.2, 1.2, m)
    P = np.tile(num.parameter_vector(), (m, 1))
    te = np.linspace(0, 5, 51)
    sol = integrate_batch(num, (0, 5), Y0, P, te, inputs={"F": 0.0}, rtol=1e-10,
                          atol=1e-12)
    for k in range(m):
        ref = simulate(num, (0, 5), x0=Y0[k], inputs={"F": 0.0}, t_eval=te, rtol=1e-10,
                       atol=1e-12, solver="c")
        np.testing.assert_array_equal(sol.y[k], ref.x)
        H = ref["H"]
        assert np.ptp(H) < 1e-7 * abs(H[0])


def test_a_failing_point_keeps_its_status_and_the_others_go_on(msd_model):
    num = msd_model
    # m = 0: dq/dt = p/m = 0/0 at the start; the step size collapses. Written into
    # the matrix directly: parameter_vector refuses it (see below).
    P = _points(num, [{"m": 1.0, "k": 1.0, "b": 0.1}, {"m": 1.0, "k": 1.0, "b": 0.1},
                      {"m": 2.0, "k": 1.0, "b": 0.1}])
    P[1, num.parameter_names.index("m")] = 0.0
    Y0 = np.array([[0.0, 1.0]] * 3)
    te = np.linspace(0, 2, 5)
    sol = integrate_batch(num, (0, 2), Y0, P, te, inputs={"F": 0.0})
    assert list(sol.success) == [True, False, True]
    assert sol.status[1] == -1 and np.isnan(sol.y[1]).all()
    # simulate() refuses m = 0 at its door, as the element's constructor does
    with pytest.raises(ParameterError, match=r"parameter 'm' = 0.0 \(m of element 'mass'\); "
                                             r"expected a positive number"):
        simulate(num, (0, 2), x0=Y0[1], inputs={"F": 0.0},
                 params={"m": 0.0, "k": 1.0, "b": 0.1}, t_eval=te, rtol=1e-3, atol=1e-6)
    # the neighbours are untouched: exactly the single-point numbers
    ref = simulate(num, (0, 2), x0=Y0[2], inputs={"F": 0.0}, params={"m": 2.0, "k": 1.0,
                                                                      "b": 0.1},
                   t_eval=te, rtol=1e-3, atol=1e-6, solver="c")
    np.testing.assert_array_equal(sol.y[2], ref.x)


def test_bad_batch_arguments_are_refused_by_name(msd_model):
    num = msd_model
    P, Y0 = _points(num, [{"m": 1, "k": 1, "b": 1}]), np.zeros((1, 2))
    with pytest.raises(ParameterError, match="y0 has shape"):
        integrate_batch(num, (0, 1), np.zeros((1, 3)), P, [0.5], inputs={"F": 0.0})
    with pytest.raises(ParameterError, match="t_eval"):
        integrate_batch(num, (0, 1), Y0, P, [2.0], inputs={"F": 0.0})
    with pytest.raises(ParameterError, match="input_values has shape"):
        integrate_batch(num, (0, 1), Y0, P, [0.5], inputs={"F": 0.0},
                        input_values=np.zeros((2, 1)))
    with pytest.raises(ParameterError, match="compiled model"):
        integrate_batch(numeric_model(msd()), (0, 1), Y0, P, [0.5], inputs={"F": 0.0})
