"""Newton's method for the block on the plane: one loop; the paths differ in the correction.

The reduced equilibrium is R(z) = K̄ z − F̄ − P f_c(u_c) = 0 with u_c = Pᵀ z the
displacements of the contact nodes and f_c their contact forces
(``fefric.contact.nodes``). :func:`newton` is a semismooth Newton method on the contact
laws written as complementarity functions of the nodal pressures and tractions, a
primal–dual active set (``fefric.contact.complementarity``). Each iteration

1. evaluates the contact response at the iterate (the return map at its trial tractions)
   and the residual R, and stops when ‖R‖ ≤ tol · max(‖F̄‖, ‖f_c‖) (:func:`converged`);
2. linearizes the complementarity functions at the traction iterate: predicted forces
   f̂ and the tangent blocks K_c (block diagonal, one dim × dim block per contact node);
3. solves the correction J Δz = K̄ z − F̄ − P f̂, J = K̄ + P K_c Pᵀ: the only thing the
   paths do differently (``path.correct``);
4. takes the step (the full step, unless it changes no node's branch and lowers the
   residual by less than half: :func:`_step_length`)
   and moves the traction iterate with it.

The traction iterate keeps a slipping node from jumping to the opposite slip direction
in one step, which is what made the full step of Newton on the displacements alone cycle
and a line search on it crawl (TRIED.md, the contact Newton). The paths
(``fefric.solve.paths``) give the same iterates to their linear solvers' tolerance:

* ``condensed`` (:class:`fefric.solve.condensed.CondensedPath`): the iterate is u_c; the
  interior DOFs are eliminated exactly with the elastic Schur complement H, and the
  correction solves the dense H + K_c;
* ``sparse`` and ``full`` (:class:`fefric.solve.sparse.SparsePath`): the iterate is z
  (its interior first equilibrated), the correction solves the sparse J; ``full`` factors
  J at every iteration (the reference), ``sparse`` reuses a factorization;
* ``iterative`` (:class:`fefric.solve.iterative.IterativePath`): J by Krylov iterations
  preconditioned with algebraic multigrid.
"""

from dataclasses import dataclass, field

import numpy as np

from ..interrupts import check as check_interrupt

__all__ = ["Iteration", "NewtonResult", "newton", "converged", "linear_rtol", "START_MARGIN"]


@dataclass(frozen=True)
class Iteration:
    """One recorded Newton iterate, as an observer of :func:`newton` sees it."""

    number: int  # 0: the start
    residual: float  # relative residual (the one compared with the tolerance)
    response: object  # the contact response at the iterate


@dataclass
class NewtonResult:
    """Outcome of one Newton solve."""

    converged: bool
    z: np.ndarray | None
    iterations: int
    residuals: list = field(default_factory=list)  # relative residual per iteration
    forces: np.ndarray | None = None  # contact forces (nc, dim) at the last iterate
    response: object = None  # contact response at the last iterate
    singular: bool = False  # stopped by a singular Jacobian


def _relative(residual, load, forces):
    ref = max(np.linalg.norm(load), np.linalg.norm(forces))
    norm = np.linalg.norm(residual)
    if not np.isfinite(norm):
        return np.inf
    return 0.0 if norm == 0.0 else norm / max(ref, 1e-300)


def linear_rtol(relative, tol, floor=1e-12, ceiling=1e-2):
    """Relative tolerance of an inexact correction of a residual whose relative size
    (:func:`_relative`, as recorded) is ``relative``: its linear residual stays below
    1e-4 of Newton's tolerance on the same scale, so the converged solution is that of
    exact corrections to far below ``tol``; never looser than ``ceiling``, never tighter
    than ``floor``. Far from the solution this is the floor; near it, a few digits."""
    if relative == 0.0:
        return ceiling
    return float(np.clip(1e-4 * tol / relative, floor, ceiling))


def _at_rounding(residuals, tol, factor=100.0):
    """The residual has stalled within ``factor`` × tol: the last three agree to a factor
    of 2. With a stiff penalty (1e8 E/h) rounding in the contact forces sets a floor
    near 1e-10 that Newton cannot go below; such a solve is converged."""
    if len(residuals) < 3:
        return False
    a, b, c = residuals[-3:]
    return max(a, b, c) <= factor * tol and min(a, b, c) >= 0.5 * max(a, b, c)


#: a start (iteration 0) is accepted within this fraction of the tolerance only
START_MARGIN = 1e-2


def converged(residuals, it, tol):
    """The stopping rule: Newton has converged at iteration ``it`` whose relative
    residual is the last of ``residuals`` (the relative residuals so far).

    Within ``tol``, or stalled at rounding (:func:`_at_rounding`). The start itself
    (``it == 0``) is accepted only within ``START_MARGIN`` × tol: a step started from
    the extrapolation of the last ones would otherwise pass on the errors it was
    accepted with, and a run of such steps (a block in stick, a steady wear patch) adds
    them up to the tolerance itself."""
    rel = residuals[-1]
    return rel <= (tol if it else START_MARGIN * tol) or _at_rounding(residuals, tol)


def _record(result, it, residual, load, forces, response, tol, max_iter):
    """Record iteration ``it`` in ``result``; True when Newton stops here (converged,
    non-finite, or at the cap)."""
    rel = _relative(residual, load, forces)
    result.residuals.append(rel)
    result.iterations, result.forces, result.response = it, forces, response
    if converged(result.residuals, it, tol):
        result.converged = True
        return True
    return not np.isfinite(rel) or it == max_iter


def newton(path, contact, load, z0, tol, max_iter, interior=True, observer=None, line_search=True):
    """Newton from ``z0`` to the relative residual ``tol`` (see the module docstring).

    Parameters
    ----------
    path : a path of ``fefric.solve.paths`` (the correction)
    contact : the contact laws at the load step, with ``evaluate(u_c)`` → (forces,
        response), ``linearize(u_c, iterate)`` → (predicted forces, tangent blocks,
        linearization) and ``tractions(response)`` → the traction iterate
        (:class:`fefric.solve.equilibrium.ContactAtStep`)
    load : (nz,) the reduced load F̄
    z0 : (nz,) the start
    tol, max_iter : relative residual to reach, corrections allowed
    interior : False when only the contact DOFs of the result are needed (a step whose
        fields are not written); the condensed path then skips the back-substitution of
        the interior DOFs, which keep ``z0`` there
    observer : called with an :class:`Iteration` for each iterate (the start included),
        after it is recorded
    line_search : False: always the full step (no shortening, :func:`_step_length`)

    Returns
    -------
    NewtonResult
    """
    x = path.begin(load, z0)
    result = NewtonResult(False, None, 0)
    iterate = None
    evaluated = None  # (x, forces, response, elastic, residual) of an accepted trial
    for it in range(max_iter + 1):
        check_interrupt()  # a Ctrl-C or SIGTERM of the run (fefric.interrupts)
        if evaluated is not None:
            _, forces, response, elastic, residual = evaluated
        else:
            forces, response, elastic, residual = _evaluate(path, contact, x)
        stop = _record(result, it, residual, load, forces, response, tol, max_iter)
        if observer is not None:
            observer(Iteration(it, result.residuals[-1], response))
        if stop:
            break
        uc = path.contact_displacement(x)
        if iterate is None:
            iterate = contact.tractions(response)
        predicted, blocks, linearization = contact.linearize(uc, iterate)
        rtol = linear_rtol(result.residuals[-1], tol)
        step = path.correct(blocks, path.subtract_forces(elastic, predicted), rtol)
        if step is None or not np.all(np.isfinite(step)):
            result.singular = True
            break
        target = linearization.after(-path.contact_displacement(step))
        norm, halvings = np.linalg.norm(residual), 3 if line_search else 0
        length, evaluated = _step_length(
            path, contact, x, step, norm, _status(response), halvings=halvings
        )
        x = x - length * step
        iterate = iterate.toward(target, length)
    result.z = path.finish(x, result.forces, z0, interior)
    return result


def _evaluate(path, contact, x):
    forces, response = contact.evaluate(path.contact_displacement(x))
    elastic = path.elastic_residual(x)  # K̄ z − F̄ (in the path's unknowns)
    return forces, response, elastic, path.subtract_forces(elastic, forces)


def _status(response):
    return None if response is None else response.status


def _step_length(path, contact, x, step, norm, status, halvings=3, enough=0.5):
    """The full step, unless no node changes its branch (open, stick, slip) and the
    full step lowers the residual norm by less than the factor ``enough``: then the best
    of 1, 1/2, 1/4, 1/8 (halving while the residual falls). Returns (length, the
    evaluation at the new iterate), which the next iteration takes as its own (a full
    step costs no extra evaluation).

    A full step that changes branches may raise the residual on its way to the solution
    (the semismooth Newton of the complementarity functions converges locally, not
    monotonically). One that changes none is a step of Newton on a smooth function,
    which near the solution lowers the residual by far more than ``enough``; when it
    does not, the function is strongly curved over the step (a superellipse near n = 1,
    where full steps can overshoot back and forth between two iterates: TRIED.md, the
    contact Newton), and a shorter step is taken."""
    trial = x - step
    values = _evaluate(path, contact, trial)
    best, best_norm = (1.0, (trial, *values)), np.linalg.norm(values[3])
    if best_norm < enough * norm or not np.array_equal(_status(values[1]), status):
        return best
    length = 0.5
    for _ in range(halvings):
        trial = x - length * step
        values = _evaluate(path, contact, trial)
        trial_norm = np.linalg.norm(values[3])
        if not trial_norm < best_norm:
            break
        best, best_norm = (length, (trial, *values)), trial_norm
        length *= 0.5
    return best
