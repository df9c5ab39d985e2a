"""The wear per cycle as a piecewise-linear function of the wear profile: each step of a
computed cycle linearized at its converged state, with the complementarity of its open
nodes kept, so that a jump can cross the entries of nodes into the contact
(:mod:`fefric.solve.cycle_jumps`).

A step of a cycle computed at the profile y₀ answers a change δ of the gap offsets (the
wear) by a change of its gaps and pressures. At the tangent blocks of the converged step
(its Newton Jacobian J, :mod:`fefric.solve.wear_sensitivity`) the gaps are affine in δ
and in the pressures p_E of the open nodes E, whose forces A_j p_j n push the block:

    g = g₀ + M δ + Φ p_E,        M = I − Nᵀ Pᵀ J⁻¹ P K N,   Φ = Nᵀ Pᵀ J⁻¹ P N A_E.

A loaded node keeps its linearized pressure p₀ + G (g − g₀) (G = ∂p/∂g = −ε; 0 where
that falls below 0); an open node follows the penalty law p = ε max(0, −g). The open
nodes that touch (the set B, by active-set iterations) solve

    (I + ε Φ_BB) p_B = −ε (g₀ + M δ)_B,

a compliance (a P-matrix: the set is unique). The wear of the step is c p, c = Δw/p of
the step at its loaded nodes and, at an open node, that of the nearest loaded one (it
slides as they do). The cycle's wear is

    F̃(y₀ + δ) = F(y₀) + Σ_steps c (p(δ) − p₀),

equal to F at y₀, with ∂F̃/∂y = A (the cycle's Jacobian) there; away from y₀ it follows
the contact as it spreads. :func:`integrate` solves dy/dn = F̃(y) over a jump.
"""

from dataclasses import dataclass

import numpy as np

from . import cycle_jumps as jumps

__all__ = ["StepResponse", "CycleResponse", "CycleModel", "stack", "wear_rate", "integrate"]

#: the active-set iterations of a step's complementarity problem: all, the first by Newton
MAX_SET_ITERATIONS, NEWTON_SET_ITERATIONS = 1000, 8


@dataclass(frozen=True)
class StepResponse:
    """One converged step linearized for the wear (see the module docstring)."""

    pressure: np.ndarray  # (nc,) p₀
    gap: np.ndarray  # (nc,) g₀
    dp_dgap: np.ndarray  # (nc,) G: −ε on the loaded nodes, 0 on the open ones
    moved: np.ndarray  # (nc, nc) M: gap change at i per unit offset at j
    entering: np.ndarray  # (m,) the open nodes
    push: np.ndarray  # (nc, m) Φ: gap change at i per unit pressure at the open node j
    scale: np.ndarray  # (nc,) c: Δw/p (open nodes: the nearest loaded node's)
    penalty: float  # ε


@dataclass(frozen=True)
class CycleResponse:
    """The steps of a computed cycle that wore, stacked (s, ...)."""

    pressure: np.ndarray  # (s, nc)
    gap: np.ndarray  # (s, nc)
    dp_dgap: np.ndarray  # (s, nc)
    moved: np.ndarray  # (s, nc, nc)
    entering: np.ndarray  # (s, m) the open nodes of each step, padded with −1
    push: np.ndarray  # (s, nc, m), padded with 0
    scale: np.ndarray  # (s, nc)
    penalty: np.ndarray  # (s,)


@dataclass(frozen=True)
class CycleModel:
    """F̃ of a cycle computed at the profile ``origin`` y₀ (nc,), whose wear was ``rate``
    F(y₀) (nc,) and whose steps are ``response`` (None: no step wore, F̃ = F(y₀))."""

    response: CycleResponse | None
    rate: np.ndarray
    origin: np.ndarray


def stack(cycle, step):
    """``cycle`` (a CycleResponse or None) with the StepResponse ``step`` appended."""
    fields = ("pressure", "gap", "dp_dgap", "moved", "scale")
    rows = {name: np.asarray(getattr(step, name))[None] for name in fields}
    rows["penalty"] = np.array([step.penalty], dtype=float)
    rows["entering"], rows["push"] = step.entering[None], step.push[None]
    if cycle is None:
        return CycleResponse(**rows)
    width = max(cycle.entering.shape[1], len(step.entering))  # the open nodes, padded

    def padded(array, value):
        pad = [(0, 0)] * (array.ndim - 1) + [(0, width - array.shape[-1])]
        return np.pad(array, pad, constant_values=value)

    for name, value in (("entering", -1), ("push", 0.0)):
        rows[name] = padded(rows[name], value)
    kept = {name: getattr(cycle, name) for name in rows}
    kept["entering"], kept["push"] = padded(cycle.entering, -1), padded(cycle.push, 0.0)
    return CycleResponse(**{name: np.concatenate([kept[name], rows[name]]) for name in rows})


def _touching(push, eps, free_gap, opened, touching):
    """(B, I + ε Φ_BB, p_B of (I + ε Φ_BB) p_B = −ε (g₀ + M δ)_B) of the open nodes
    ``opened`` that ``touching`` marks; ``push`` Φ of the open nodes."""
    b = opened[touching]
    matrix = np.eye(len(b)) + eps * push[b][:, touching]
    pressure_b = np.linalg.solve(matrix, -eps * free_gap[b]) if len(b) else np.zeros(0)
    return b, matrix, pressure_b


def _step_pressure(cycle, s, delta, guess, derivatives=True):
    """(p(δ) (nc,), ∂p/∂δ (nc, nc; None without ``derivatives``), the open nodes that
    touch) of step ``s`` of ``cycle``."""
    moved, eps, dp_dgap = cycle.moved[s], cycle.penalty[s], cycle.dp_dgap[s]
    opened = cycle.entering[s]
    opened = opened[opened >= 0]
    push = cycle.push[s][:, : len(opened)]
    loaded = dp_dgap != 0.0
    free_gap = cycle.gap[s] + moved @ delta  # g₀ + M δ
    touching = guess[opened]  # of the open nodes
    # B by semismooth Newton (every violated node switched at once), which converges in a
    # few iterations or cycles; then by Murty's least-index principal pivoting (one node
    # at a time), which ends: I + ε Φ_BB is a compliance (a P-matrix)
    for iteration in range(MAX_SET_ITERATIONS):
        b, matrix, pressure_b = _touching(push, eps, free_gap, opened, touching)
        gap = free_gap[opened] + push[opened][:, touching] @ pressure_b
        violated = np.where(touching, 0.0, gap) < 0.0  # off B, g < 0
        violated[touching] = pressure_b < 0.0  # on B, p < 0
        if not violated.any():
            break
        if iteration < NEWTON_SET_ITERATIONS:
            touching ^= violated
        else:
            touching[np.argmax(violated)] ^= True
    else:  # the last set tried
        b, matrix, pressure_b = _touching(push, eps, free_gap, opened, touching)
    gap = free_gap + push[:, touching] @ pressure_b
    trial = cycle.pressure[s] + dp_dgap * (gap - cycle.gap[s])
    # a loaded node whose pressure would fall below 0 carries 0; one at 0, as the penalty
    # law's, holds (fefric.contact.complementarity)
    holds = loaded & (trial >= 0.0)
    pressure = np.where(holds, trial, 0.0)
    pressure[b] = pressure_b
    switched = np.zeros(len(delta), bool)
    switched[b] = True
    if not derivatives:
        return pressure, None, switched
    # ∂/∂δ at the set B: dp_B = −(I + ε Φ_BB)⁻¹ ε M_B, dg = M + Φ_:B dp_B
    dgap = moved.copy()
    derivative = np.zeros((len(delta), len(delta)))
    if len(b):
        derivative[b] = np.linalg.solve(matrix, -eps * moved[b])
        dgap += push[:, touching] @ derivative[b]
    derivative[holds] = dp_dgap[holds, None] * dgap[holds]
    return pressure, derivative, switched


def wear_rate(model, y, guess=None, jacobian=True):
    """(F̃(y) (nc,), ∂F̃/∂y (nc, nc; None if not ``jacobian``), the set B of each step
    (s, nc)) of the CycleModel ``model`` at the profile ``y`` (``guess``: the sets to
    start from)."""
    delta = np.asarray(y, dtype=float) - model.origin
    rate = np.array(model.rate, dtype=float)
    derivative = np.zeros((len(delta), len(delta))) if jacobian else None
    cycle = model.response
    if cycle is None:
        return rate, derivative, guess
    steps = len(cycle.penalty)
    guess = np.zeros((steps, len(delta)), bool) if guess is None else guess
    switched = np.zeros_like(guess)
    for s in range(steps):
        pressure, step_derivative, switched[s] = _step_pressure(cycle, s, delta, guess[s], jacobian)
        c = cycle.scale[s]
        rate += c * (pressure - cycle.pressure[s])
        if jacobian:
            derivative += c[:, None] * step_derivative
    return rate, derivative, switched


def integrate(model, start, h, tolerance):
    """The profile after h cycles of dy/dn = F̃(y) from ``start`` (nc,), F̃ that of the
    CycleModel ``model``, and the number of steps: ROS2 steps with the exact Jacobian of
    F̃ (:mod:`fefric.solve.cycle_jumps`), each within ``tolerance`` (absolute, on y); a
    step across an entry, where F̃ has a kink, is shortened by its error."""
    y = np.asarray(start, dtype=float).copy()
    done, dt, sets, steps = 0.0, float(h), None, 0
    while done < h * (1.0 - 1e-12):
        dt = min(dt, h - done)
        rate, jacobian, sets = wear_rate(model, y, sets)
        k1 = jumps.stage_one(rate, jacobian, dt)
        rate_two, _, _ = wear_rate(model, y + dt * k1, sets, jacobian=False)
        new, raw = jumps.stage_two(y, rate, rate_two, jacobian, dt)
        error = float(np.max(np.abs(jumps.filtered_error(raw, jacobian, dt)), initial=0.0))
        steps += 1
        if error <= tolerance or dt <= h * 1e-6:
            y, done = new, done + dt
        dt = jumps.next_jump(dt, error, tolerance, order=2)
    return y, steps
