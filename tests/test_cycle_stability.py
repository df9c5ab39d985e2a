"""The stability of a cycle jump on a real wear problem: the explicit jump's bound
2/|λ|max of the wear Jacobian, the node-to-node oscillation of the pressure past it, and
the implicit jumps that are stable far beyond it."""

from dataclasses import replace

import numpy as np
from test_cycles import block

from fefric.solve import cycle_jumps as jumps
from fefric.solve import wear_surrogate as surrogate
from fefric.solve.cycle_state import SECOND, profile_of, with_profile
from fefric.solve.march import advance, initial_state
from fefric.solve.model import build_model
from fefric.solve.plan import scene_plan
from fefric.solve.stepping import StepSolver


class _Run:
    """A march driven by hand: computed cycles, and profiles set between them."""

    def __init__(self, scene):
        self.model = build_model(scene)
        self.stepper = StepSolver(self.model, scene.solver, scene.contact, scene.wear_law)
        self.plan = scene_plan(scene, self.model.dim, self.model.block.h_contact)
        self.state = self.plan.start(initial_state(self.model, scene.contact, scene.wear_law))

    def step(self):
        step = self.plan.next_step(self.state)
        before = self.plan.before_step(self.state, step)
        after, report = advance(self.model, self.stepper, before, step)
        self.state = self.plan.after_step(self.model, self.stepper, before, after, step, report)
        return report

    def until_second_cycle(self):
        """The press and the first cycle: the wear Jacobian A of that cycle."""
        while not (self.state.cycles.kind == SECOND and self.state.cycles.phase == 0):
            self.step()
        model = self.state.cycles.jump_model
        return surrogate.wear_rate(model, model.origin)[1]

    def cycle(self):
        """One computed cycle: its wear per cycle F and the pressures of its last step."""
        start = profile_of(self.state.contact)
        for _ in range(self.plan.length):
            report = self.step()
        return profile_of(self.state.contact).minus(start).wear, report.result.response.pressure

    def add_wear(self, increment):
        profile = profile_of(self.state.contact)
        profile = replace(profile, wear=profile.wear + increment)
        contact = with_profile(self.state.contact, profile, self.plan.spacing)
        self.state = replace(self.state, contact=contact)


def _scene(tolerance=None):
    """The block of test_cycles; with a tolerance its plan gives the wear Jacobian of a
    cycle, without one its cycles are computed one by one (the jumps are set by hand)."""
    cycles = {"count": 10_000} if tolerance is None else {"count": 10_000, "tolerance": tolerance}
    return block(cycles, gamma=2.0)


def _oscillation(values, order):
    """The node-to-node part of a field along the face: the mean |second difference|
    over the mean |value| (0 for a straight line)."""
    v = values[order]
    return float(np.mean(np.abs(np.diff(v, 2))) / max(np.mean(np.abs(v)), 1e-300))


def test_explicit_jumps_past_the_bound_make_the_pressure_oscillate():
    """Explicit jumps y ← y + h F(y), h in cycles, with the real wear of computed cycles:
    at half the bound 2/|λ|max of the wear Jacobian the pressure keeps its shape (the
    box's edge peaks); at three times it the node-to-node mode grows from jump to jump
    and the pressure oscillates from node to node."""
    limit = jumps.explicit_limit(_Run(_scene(1e-2)).until_second_cycle())
    results = {}
    for factor in (0.5, 3.0):
        run = _Run(_scene())
        order = np.argsort(run.model.node_to_plane.coordinates[:, 0])
        wiggles = []
        for _ in range(6):
            rate, pressure = run.cycle()
            run.add_wear((factor * limit - 1.0) * rate)  # the cycle counts once itself
            wiggles.append(_oscillation(pressure, order))
        results[factor] = wiggles
    assert 1.0 < limit < 20.0  # a stiff problem: the bound is a few cycles
    below, above = results[0.5], results[3.0]
    assert max(below) < 1.5 * below[0]  # the box's edge peaks, not growing
    assert above[-1] > 5 * below[-1]
    assert above[-1] > 4 * above[0]  # growing from jump to jump


def test_the_implicit_jump_damps_the_stiff_modes():
    """The real wear Jacobian A: the explicit jump's amplification I + h A has a mode
    growing past h = 2/|λ|max; ROS2's R(h A) = (I + (1 − 2γ) h A)(I − γ h A)⁻² damps every
    mode at 20 times that (L-stable: R → 0 for the stiffest)."""
    jacobian = _Run(_scene(1e-2)).until_second_cycle()
    limit = jumps.explicit_limit(jacobian)
    eigenvalues = np.linalg.eigvals(jacobian)
    assert np.all(eigenvalues.real <= 1e-12 * np.max(np.abs(eigenvalues)))  # wear relaxes
    for factor, stable in ((0.9, True), (1.1, False)):
        growth = np.max(np.abs(1.0 + factor * limit * eigenvalues))
        assert (growth <= 1.0 + 1e-12) == stable
    z = 20 * limit * eigenvalues
    ros2 = (1 + (1 - 2 * jumps.GAMMA) * z) / (1 - jumps.GAMMA * z) ** 2
    assert np.max(np.abs(ros2)) <= 1.0 + 1e-12
    stiffest = np.argmax(np.abs(eigenvalues))
    assert abs(ros2[stiffest]) < 0.1
