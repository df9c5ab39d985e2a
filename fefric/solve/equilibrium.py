"""The equilibrium of the block at one load: Newton, inside augmented-Lagrangian updates.

:class:`Equilibrium` solves the block at one load point (time, loaded-boundary values,
the counterface's angle) from a start and the committed contact state, and commits the
contact state of its solution; what a load step does around it (the start, wear, step
cutting) is :class:`fefric.solve.stepping.StepSolver`'s.
"""

from dataclasses import dataclass, replace

import numpy as np

from ..fem.constraints import LoadMode
from .newton import NewtonResult, newton

__all__ = ["ContactAtStep", "Equilibrium", "Solved", "split_values"]


def split_values(modes, values):
    """(prescribed displacements, total forces) per component of the loaded boundary."""
    dim = len(modes)
    disp, force = np.zeros(dim), np.zeros(dim)
    for c, mode in enumerate(modes):
        if mode is LoadMode.DISPLACEMENT:
            disp[c] = values[c]
        elif mode is LoadMode.FORCE:
            force[c] = values[c]
    return disp, force


class ContactAtStep:
    """The contact laws of the contact nodes at one load (time, prescribed displacement
    of the contact DOFs, committed state, the counterface's angle), in the form
    :func:`fefric.solve.newton.newton` uses: ``evaluate``, ``linearize`` and ``tractions``
    of u_c (nc, dim)."""

    def __init__(self, contact, prescribed, time, state, angle=0.0):
        self.contact = contact
        self.prescribed = prescribed  # (nc, dim) prescribed part of the contact DOFs
        self.time = time
        self.state = state
        self.angle = angle
        self.tractions = contact.tractions

    def evaluate(self, uc):
        """(forces, response); NaN forces where the return map has no solution."""
        try:
            return self.contact.response(uc + self.prescribed, self.time, self.state, self.angle)
        except FloatingPointError:
            return np.full_like(uc, np.nan), None

    def linearize(self, uc, iterate):
        """(predicted forces, tangent blocks, linearization) at the traction iterate."""
        try:
            return self.contact.linearize(
                uc + self.prescribed, self.time, self.state, iterate, self.angle
            )
        except FloatingPointError:
            nan = np.full_like(uc, np.nan)
            return nan, np.full(uc.shape + uc.shape[-1:], np.nan), None


@dataclass
class Solved:
    """Newton's result at a load; when converged, the full displacement and the contact
    state committed at it."""

    newton: NewtonResult
    iterations: int  # of all augmentations
    displacement: np.ndarray | None = None  # full (ndof,)
    state: object = None  # the committed ContactState; None: not converged


class Equilibrium:
    """Newton at one load, repeated with updated multipliers (the augmented Lagrangian)
    until the penetration is below the tolerance; ``options`` a StepOptions."""

    def __init__(self, model, settings, contact_settings, options, on_message):
        self.model, self.settings, self.options = model, settings, options
        self.on_message = on_message
        self.augmented = contact_settings.method == "augmented"
        self.penetration_tol = contact_settings.tolerance * model.block.h_contact
        self.max_augmentations = contact_settings.max_augmentations

    def solve(self, start, point, modes, state, interior=True):
        """:class:`Solved` at the load point ``point`` (a LoadPoint) from the displacement
        ``start`` and the committed ``state``; ``interior``: see
        :meth:`fefric.solve.stepping.StepSolver.step`."""
        model = self.model
        mode_system = model.system_for(modes)
        system = mode_system.system
        disp, force = split_values(modes, point.values)
        load = system.reduced_load(disp, force)
        prescribed = system.prescribed_displacement(disp)[model.contact_dofs]
        z0, iterations = system.restrict(start), 0
        for _ in range(self.max_augmentations if self.augmented else 1):
            result = self._newton(mode_system.path, prescribed, point, state, load, z0, interior)
            iterations += result.iterations
            if not result.converged:
                return Solved(result, iterations)
            z0 = result.z
            if not self.augmented:
                break
            gap = model.node_to_plane.gap(
                result.z[mode_system.contact_index] + prescribed, point.time, state
            )
            penetration = np.max(-gap, where=result.response.pressure > 0, initial=0.0)
            state = replace(state, multiplier=result.response.pressure.copy())
            if penetration <= self.penetration_tol:
                break
        else:
            self.on_message(
                f"augmented Lagrangian: penetration {penetration:.3g} > tolerance "
                f"{self.penetration_tol:.3g} after {self.max_augmentations} updates"
            )
        return self._committed(result, iterations, system.expand(result.z, disp), point, state)

    def _newton(self, path, prescribed, point, state, load, z0, interior):
        node_to_plane = self.model.node_to_plane
        if not point.friction:  # a frictionless segment of a frictional scene
            node_to_plane = replace(node_to_plane, law=None, free_sliding=True)
        contact = ContactAtStep(node_to_plane, prescribed, point.time, state, point.angle)
        tol, cap = self.settings.tolerance, self.settings.max_iterations
        observer, line_search = self.options.observer, self.options.line_search
        return newton(path, contact, load, z0, tol, cap, interior, observer, line_search)

    def _committed(self, result, iterations, u, point, state):
        """The converged solve with the contact state committed at ``u``."""
        resp, model = result.response, self.model
        committed = model.node_to_plane.commit(
            u[model.contact_dofs], point.time, state, resp, point.angle
        )
        if self.augmented:
            committed = replace(committed, multiplier=resp.pressure.copy())
        return Solved(result, iterations, u, committed)
