"""One load step: Newton (inside augmented-Lagrangian updates), with step cutting."""

from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConvergenceError

__all__ = ["StepResult", "StepSolver"]


@dataclass
class StepResult:
    """A converged step: reduced solution, contact response, the committed state."""

    z: np.ndarray
    displacement: np.ndarray  # full (ndof,)
    forces: np.ndarray  # (nc, dim) contact forces on the block
    response: object
    state: object  # committed ContactState
    iterations: int  # Newton iterations (all sub-steps and augmentations)
    residuals: list  # residual history of the last Newton solve
    cuts: int


class StepSolver:
    """Solves the steps of a model with a chosen Newton path."""

    def __init__(self, model, newton, settings, contact_settings, on_message=None):
        self.model = model
        self.newton = newton
        self.settings = settings
        self.augmented = contact_settings.method == "augmented"
        self.penetration_tol = contact_settings.tolerance * model.block.h_contact
        self.max_augmentations = contact_settings.max_augmentations
        self.on_message = on_message or (lambda text: None)

    def _values(self, values):
        """(prescribed displacements, total forces) per component from a step's values."""
        disp = np.zeros(self.model.dim)
        force = np.zeros(self.model.dim)
        for c, mode in enumerate(self.model.modes):
            if mode == "displacement":
                disp[c] = values[c]
            elif mode == "force":
                force[c] = values[c]
        return disp, force

    def _solve(self, z0, time, values, state):
        """Newton at (time, values) from the committed ``state``; None if it fails."""
        model, system = self.model, self.model.system
        disp, force = self._values(values)
        load = system.reduced_load(disp, force)
        up = system.prescribed_displacement(disp)
        contact_up = up[model.dim * model.block.contact_nodes[:, None] + np.arange(model.dim)]
        iterations = 0
        for _ in range(self.max_augmentations if self.augmented else 1):

            def contact(uc, state=state):
                return model.contact.evaluate(uc + contact_up, time, state)

            result = self.newton.solve(
                load, contact, z0, self.settings.tolerance, self.settings.max_iterations
            )
            iterations += result.iterations
            if not result.converged:
                return None, iterations
            z0 = result.z
            if not self.augmented:
                break
            gap = model.contact.gap(result.z[model.contact_index] + contact_up, time, state)
            penetration = np.max(-gap, where=result.response.pressure > 0, initial=0.0)
            state = replace(state, multiplier=result.response.pressure.copy())
            if penetration <= self.penetration_tol:
                break
        else:
            self.on_message(
                f"augmented Lagrangian: penetration {penetration:.3g} > tolerance "
                f"{self.penetration_tol:.3g} after {self.max_augmentations} updates"
            )
        u = system.expand(result.z, disp)
        uc = u[model.dim * model.block.contact_nodes[:, None] + np.arange(model.dim)]
        committed = model.contact.commit(uc, time, state, result.response)
        if self.augmented:
            committed = replace(committed, multiplier=result.response.pressure.copy())
        return (result, u, committed), iterations

    def step(self, z, time_old, values_old, time, values, state, step_number):
        """Advance from the converged (time_old, values_old, state) to (time, values).

        On failure the increment is halved (up to ``max_cuts`` times); sub-steps are
        solved and committed internally. Raises ConvergenceError when cutting fails.
        """
        todo = [(time, np.asarray(values, dtype=float))]
        t0, v0 = time_old, np.asarray(values_old, dtype=float)
        cuts, total_iterations, depth = 0, 0, 0
        while todo:
            t1, v1 = todo[-1]
            solved, iterations = self._solve(z, t1, v1, state)
            total_iterations += iterations
            if solved is None:
                depth += 1
                cuts += 1
                if depth > self.settings.max_cuts:
                    raise ConvergenceError(
                        f"step {step_number}: Newton did not converge after "
                        f"{self.settings.max_cuts} step cuts (t = {t1:.6g})"
                    )
                self.on_message(f"step {step_number}: Newton failed, cutting the increment")
                todo.append((0.5 * (t0 + t1), 0.5 * (v0 + v1)))
                continue
            result, u, state = solved
            z, t0, v0 = result.z, t1, v1
            todo.pop()
            depth = max(depth - 1, 0)
        return StepResult(
            z, u, result.forces, result.response, state, total_iterations, result.residuals, cuts
        )
