"""The jump rules of fefric.solve.cycle_jumps on model equations whose solutions are known:
ROS2 (the integrator of a jump's F̃) with its order, its stability on stiff equations and
its embedded estimate; the corrected jump with the order of its error and of its
estimate; and the explicit jump's stability bound."""

import numpy as np
import pytest

from fefric.solve import cycle_jumps as jumps


def _wear_like(y):
    """A stiff, nonlinear model of the wear per cycle: a fast local relaxation of each
    depth towards its neighbours' mean (λ ≈ −50) and a slow decay of the mean."""
    coupling = np.array([[-50.0, 49.0], [49.0, -50.0]])
    return coupling @ y - 0.1 * y**2


def _jacobian(y):
    return np.array([[-50.0, 49.0], [49.0, -50.0]]) - 0.2 * np.diag(y)


def _integrate(y0, total, jumps_count, exact_jacobian=True):
    """ROS2 over ``total`` cycles in ``jumps_count`` equal jumps."""
    y, h = np.array(y0, dtype=float), total / jumps_count
    for _ in range(jumps_count):
        a = _jacobian(y) if exact_jacobian else np.diag(np.diag(_jacobian(y)))
        rate = _wear_like(y)
        k1 = jumps.stage_one(rate, a, h)
        y, _ = jumps.stage_two(y, rate, _wear_like(y + h * k1), a, h)
    return y


def _reference(y0, total):
    from scipy.integrate import solve_ivp

    solution = solve_ivp(
        lambda t, y: _wear_like(y),
        (0.0, total),
        y0,
        method="Radau",
        rtol=1e-12,
        atol=1e-14,
        jac=lambda t, y: _jacobian(y),
    )
    return solution.y[:, -1]


def test_the_jump_rule_is_of_second_order():
    """Halving the jump divides the error by 4 (fitted order 2 ± 0.15)."""
    y0, total = np.array([1.0, 0.2]), 2.0
    reference = _reference(y0, total)
    counts = [64, 128, 256, 512]
    errors = [np.max(np.abs(_integrate(y0, total, n) - reference)) for n in counts]
    order = -np.polyfit(np.log(counts), np.log(errors), 1)[0]
    assert abs(order - 2.0) < 0.15


def test_a_jacobian_without_the_stiff_coupling_costs_the_accuracy():
    """The Jacobian's diagonal alone (the coupling of the fast mode left out) keeps the
    jumps bounded but makes them far less accurate at the same length: A must hold the
    stiff modes (what the wear Jacobian's pressure sensitivities give)."""
    y0, total = np.array([1.0, 0.2]), 2.0
    reference = _reference(y0, total)
    full = np.max(np.abs(_integrate(y0, total, 32) - reference))
    diagonal = np.max(np.abs(_integrate(y0, total, 32, exact_jacobian=False) - reference))
    assert diagonal > 100 * full


def test_long_jumps_on_a_stiff_equation_stay_bounded():
    """Jumps 40 times the explicit bound 2/|λ| give a bounded, non-oscillating solution
    (ROS2 is L-stable); explicit (Euler) jumps of the same length blow up."""
    y0 = np.array([1.0, 0.2])
    limit = jumps.explicit_limit(_jacobian(y0))
    h = 40 * limit
    y, euler = y0.copy(), y0.copy()
    for _ in range(20):
        a = _jacobian(y)
        rate = _wear_like(y)
        k1 = jumps.stage_one(rate, a, h)
        y, _ = jumps.stage_two(y, rate, _wear_like(y + h * k1), a, h)
    for _ in range(3):
        euler = euler + h * _wear_like(euler)
    reference = _reference(y0, 20 * h)
    assert np.max(np.abs(y - reference)) < 1e-4 * np.max(np.abs(y0))
    assert np.max(np.abs(euler)) > 1e3 * np.max(np.abs(y0))


def test_the_error_estimate_is_of_first_order_solution():
    """The embedded estimate (h/2)(k1 + k2) is the local error of the first-order
    solution: it falls as h² (fitted order 2 ± 0.2) and is within a factor 2 of the true
    local error of y_n + h k1."""
    y0 = np.array([1.0, 0.2])
    hs = np.array([4e-4, 2e-4, 1e-4, 5e-5])
    estimates, actual = [], []
    for h in hs:
        a = _jacobian(y0)
        rate = _wear_like(y0)
        k1 = jumps.stage_one(rate, a, h)
        _, raw = jumps.stage_two(y0, rate, _wear_like(y0 + h * k1), a, h)
        estimates.append(np.max(np.abs(raw)))
        actual.append(np.max(np.abs(y0 + h * k1 - _reference(y0, h))))
    order = np.polyfit(np.log(hs), np.log(estimates), 1)[0]
    assert abs(order - 2.0) < 0.2
    ratio = np.array(estimates) / np.array(actual)
    assert np.all((ratio > 0.5) & (ratio < 2.0))


def test_next_jump_follows_the_estimate():
    """An error at the tolerance keeps the jump (times the safety factor); eight times the
    tolerance halves it (the estimate grows as h³); four times halves a ROS2 step (its
    estimate as h²); the change is bounded."""
    assert jumps.next_jump(10.0, 1e-2, 1e-2) == pytest.approx(10.0 * jumps.SAFETY)
    assert jumps.next_jump(10.0, 8e-2, 1e-2) == pytest.approx(5.0 * jumps.SAFETY)
    assert jumps.next_jump(10.0, 4e-2, 1e-2, order=2) == pytest.approx(5.0 * jumps.SAFETY)
    assert jumps.next_jump(10.0, 1e-12, 1e-2) == pytest.approx(10.0 * jumps.GROW)
    assert jumps.next_jump(10.0, 1e6, 1e-2) == pytest.approx(10.0 * jumps.SHRINK)


def _linearized_jump(y0, h):
    """ỹ(h) of y' = F(y0) + A0 (y − y0), A0 = F'(y0), in closed form (the jump's F̃ when
    nothing enters the contact)."""
    from scipy.linalg import expm

    a0 = _jacobian(y0)
    return y0 + np.linalg.solve(a0, (expm(h * a0) - np.eye(len(y0))) @ _wear_like(y0))


@pytest.mark.parametrize("y0", [np.array([1.0, 0.2]), np.array([1.0, 1.0])])
def test_the_corrected_jump_is_of_third_order_and_its_estimate_is_the_error_of_the_predictor(
    y0,
):
    """A jump from y0 with F̃ the linearization of the stiff model there: halving h divides
    the error of ỹ(h) by 8 (the defect grows as h²), the estimate (h/3) d is that error
    to within 15 %, and the corrected jump is more accurate still (fitted order ≥ 3.5):
    the cycle at the jump's end is worth more than an estimate."""
    hs = np.array([0.004, 0.002, 0.001, 0.0005])  # h |λ|max ≤ 0.4: the asymptotic range
    predictor, corrected, ratio = [], [], []
    for h in hs:
        end = _linearized_jump(y0, h)
        predicted = _wear_like(y0) + _jacobian(y0) @ (end - y0)
        new, estimate = jumps.corrected_jump(end, _wear_like(end), predicted, _jacobian(end), h)
        exact = _reference(y0, h)
        predictor.append(np.max(np.abs(end - exact)))
        corrected.append(np.max(np.abs(new - exact)))
        ratio.append(np.max(np.abs(estimate)) / predictor[-1])
    order_predictor = np.polyfit(np.log(hs), np.log(predictor), 1)[0]
    order_corrected = np.polyfit(np.log(hs), np.log(corrected), 1)[0]
    assert abs(order_predictor - 3.0) < 0.15
    assert order_corrected >= 3.5
    assert np.all(np.abs(np.array(ratio) - 1.0) < 0.15)


def test_explicit_limit_is_where_euler_jumps_start_to_grow():
    """Euler jumps y ← y + h A y on a symmetric A: bounded below 2/|λ|max, growing
    above it, with the node-to-node (alternating) eigenvector."""
    n = 12
    a = -(2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1))  # λ in (−4, 0)
    limit = jumps.explicit_limit(a)
    assert limit == pytest.approx(2.0 / np.max(np.abs(np.linalg.eigvalsh(a))))
    y0 = np.random.default_rng(0).normal(size=n)
    for factor, grows in ((0.95, False), (1.05, True)):
        y = y0.copy()
        for _ in range(400):
            y = y + factor * limit * (a @ y)
        assert (np.max(np.abs(y)) > np.max(np.abs(y0))) == grows
    alternating = np.sign(y[:-1]) != np.sign(y[1:])
    assert alternating.mean() > 0.9  # the oscillation is from node to node
