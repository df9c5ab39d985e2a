"""Wear of a block sliding under a dead load against closed forms of eqns (33)–(37).

A block (ν = 0) is pressed by a total normal force F on its top face (the top moves
rigidly in the normal direction) and its top is then driven tangentially by s in the
direction β of the plane. Two facts make the references analytic:

* With a friction law scaled down by 1e-9 the frictional moment is negligible, the
  pressure is uniform, p = F/A, and every node slips by the top's displacement s; so
  w = γ p s d̃(β)^q at every node, d̃ from the paper's closed form (eqn 46 with the
  sign of ERRATA §2; d̃ = c1, c2 exactly on the orthotropy axes).
* With a law of finite size the pressure is not uniform, but Σ A_i p_i = F and in
  steady sliding every node slips by the top's increment: the worn volume per step is
  γ F Δs d̃(β)^q whatever the pressure distribution.
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from fefric.io.output import read_checkpoint
from fefric.io.scene import scene_from_dict
from fefric.laws import jacobs_model, point_rule
from fefric.laws.fitting import fit_limit, fit_wear
from fefric.run import run_scene

SCALE = 1e-9  # friction "off" to this relative size: uniform pressure
C1, C2, THETA, P_POT = 0.4, 0.2, 0.5, 0.75
FORCE = 0.005  # total normal force on the top face; area 1 → p = 0.005


def elliptic_dissipation_factor(beta, c1=C1, c2=C2, theta=THETA, p=P_POT):
    """d̃(β) = t_n of the elliptic law with the elliptic potential, eqn (46)₁ (by hand)."""
    b = np.asarray(beta, dtype=float) - theta
    m = c2 / c1
    root = np.sqrt(np.cos(b) ** 2 + (m ** (2 * p - 1) * np.sin(b)) ** 2)
    return c1 * (np.cos(b) ** 2 + m ** (2 * p) * np.sin(b) ** 2) / root


def block_scene(beta, stroke, gamma, q, scale=1.0, steps=10, fraction=0.0, friction=None):
    """A 3D block [0,1]² × [0,0.5] pressed by FORCE, then its top driven by ``stroke``
    in direction ``beta``."""
    friction = friction or {
        "limit": "elliptic",
        "c1": C1 * scale,
        "c2": C2 * scale,
        "theta": THETA,
        "potential": "elliptic",
        "p": P_POT,
    }
    dx, dy = stroke * np.cos(beta), stroke * np.sin(beta)
    return scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [4, 4, 2]},
            "material": {"E": 1.0, "nu": 0.0},
            "contact": {"penalty_normal": 100.0, "penalty_tangential": 100.0},
            "friction": friction,
            "wear": {"gamma": gamma, "q": q, "counterface_fraction": fraction},
            "load": [
                {"steps": 2, "displacement": [0.0, 0.0, "free"], "force": ["free", "free", -FORCE]},
                {
                    "steps": steps,
                    "displacement": [float(dx), float(dy), "free"],
                    "force": ["free", "free", -FORCE],
                },
            ],
        }
    )


def history(out_dir):
    with open(Path(out_dir) / "history.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


@pytest.mark.parametrize("q", [1.0, 2.5])
@pytest.mark.parametrize(
    "beta, d_exact",
    [(THETA, C1), (THETA + np.pi / 2, C2), (THETA + np.pi, C1), (0.9, None), (-2.0, None)],
)
def test_uniform_pressure_wear_is_gamma_p_s_d_to_the_q(out_dir, beta, d_exact, q):
    stroke = 0.05
    d = (elliptic_dissipation_factor(beta) if d_exact is None else d_exact) * SCALE
    gamma = 2e-4 / d**q  # w ≈ 5e-8: far below the elastic approach
    run_scene(block_scene(beta, stroke, gamma, q, scale=SCALE), out_dir, write=False)
    arrays, _ = read_checkpoint(out_dir)
    expected = gamma * FORCE * stroke * d**q
    np.testing.assert_allclose(arrays["contact.wear"], expected, rtol=1e-8, atol=0.0)


def test_uniform_pressure_wear_in_2d_both_directions(out_dir):
    """Plane strain, p = F/L; sliding back (β = π) wears as much as forward (d̃(π) = c1)."""
    force, length, stroke = 0.01, 2.0, 0.04
    wear = {}
    for sign in (1.0, -1.0):
        scene = scene_from_dict(
            {
                "mesh": {"box": [length, 0.5], "cells": [8, 2]},
                "material": {"E": 1.0, "nu": 0.0},
                "friction": {"limit": "elliptic", "c1": 0.3 * SCALE, "c2": 0.1 * SCALE},
                "wear": {"gamma": 1e5, "q": 2.0},
                "load": [
                    {"steps": 2, "displacement": [0.0, "free"], "force": ["free", -force]},
                    {
                        "steps": 8,
                        "displacement": [sign * stroke, "free"],
                        "force": ["free", -force],
                    },
                ],
            }
        )
        folder = out_dir / f"run{sign:+.0f}"
        run_scene(scene, folder, write=False)
        wear[sign] = read_checkpoint(folder)[0]["contact.wear"]
    expected = 1e5 * (force / length) * stroke * (0.3 * SCALE) ** 2
    np.testing.assert_allclose(wear[1.0], expected, rtol=1e-8, atol=0.0)
    np.testing.assert_allclose(wear[-1.0], expected, rtol=1e-8, atol=0.0)


def lumped_areas_of_grid(position, h=0.25, n=4):
    """Lumped areas of the 4 × 4 face grid of :func:`block_scene` from plane positions."""
    index = np.rint(position / h).astype(int)
    assert np.all((index >= 0) & (index <= n)) and np.allclose(position, index * h, atol=0.02)
    weight = np.where((index == 0) | (index == n), 0.5 * h, h)
    return weight[:, 0] * weight[:, 1]


@pytest.mark.parametrize("fraction", [0.0, 0.25])
def test_archard_worn_volume_is_gamma_times_dissipated_energy(out_dir, fraction):
    """q = 1, finite friction, forward and back: V = γ D at every step (eqn 33), of
    which the block's nodes carry (1 − f) γ D."""
    gamma = 0.02
    run_scene(
        reciprocating(block_scene(0.9, 0.05, gamma, 1.0, fraction=fraction)), out_dir, write=False
    )
    h = history(out_dir)
    assert h["dissipated_energy"][-1] > 0.0
    np.testing.assert_allclose(
        h["wear_volume"], gamma * h["dissipated_energy"], rtol=1e-9, atol=1e-18
    )
    arrays, _ = read_checkpoint(out_dir)
    areas = lumped_areas_of_grid(arrays["contact.tangential_position"])
    assert areas.sum() == pytest.approx(1.0, rel=1e-14)
    block_volume = areas @ arrays["contact.wear"]
    assert block_volume == pytest.approx((1.0 - fraction) * h["wear_volume"][-1], rel=1e-9)


def reciprocating(scene):
    """The scene with a third segment sliding the top back to its start."""
    from fefric.io.scene import scene_to_dict

    d = scene_to_dict(scene)
    back = dict(d["load"][1])
    back["displacement"] = [0.0, 0.0, "free"]
    d["load"].append(back)
    return scene_from_dict(d)


def steady_rate(out_dir, stroke, steps, skip=8):
    """Worn volume per unit normal force and sliding distance over the steady steps."""
    volume = history(out_dir)["wear_volume"]
    increments = np.diff(volume[2 + skip :])
    step_length = stroke / steps
    return increments / (FORCE * step_length)


def test_two_directions_give_the_ratio_of_j(out_dir):
    """Finite friction: the steady wear rates at β1, β2 are γ d̃(β)^q, ratio (d̃1/d̃2)^q."""
    q, gamma, stroke, steps = 2.0, 1e-3, 0.12, 16
    rates = {}
    for beta in (THETA, THETA + np.pi / 2, 1.4):
        folder = out_dir / f"beta{beta:.3f}"
        run_scene(block_scene(beta, stroke, gamma, q, steps=steps), folder, write=False)
        rates[beta] = steady_rate(folder, stroke, steps)
    for beta, rate in rates.items():
        np.testing.assert_allclose(
            rate, gamma * elliptic_dissipation_factor(beta) ** q, rtol=1e-6, err_msg=f"β={beta}"
        )
    ratio = rates[THETA].mean() / rates[THETA + np.pi / 2].mean()
    assert ratio == pytest.approx((C1 / C2) ** q, rel=1e-6)  # = 4
    ratio = rates[1.4].mean() / rates[THETA].mean()
    assert ratio == pytest.approx((elliptic_dissipation_factor(1.4) / C1) ** q, rel=1e-6)


def test_jacobs_fit_reproduced_by_sliding_at_several_directions(out_dir):
    """Eqn (37): t_n = a1 + a2 (1 − cos β)³, rate = a3 t_n^q.

    What is compared, honestly:
    1. An orthotropic law (Fourier, p = 0 so α = β and t_n = f) is fitted to Jacobs'
       t_n on β ∈ [0, π/2] only: every law of the paper is π-periodic and symmetric
       about the axes, Jacobs' fit is not (ERRATA §3.9). The fit matches t_n to ~3 %.
    2. The FE block slid at several β with that law and γ = a3, q = 2.78 is used as a
       tribometer: its friction coefficient (resultant forces) and wear rate (worn
       volume per F per distance, divided by the 1e-3 of γ = 1e-3 a3). ``fit_wear`` on
       these recovers a3 and q to 1e-6:
       the FE wear follows rate = a3 t_n^q exactly.
    3. Against eqn (37) itself the rates agree only within the law fit, ≤ q × 3 %.
    """
    a1, a2, a3, q = 0.111, 0.018, 6.72, 2.78
    RATE_UNIT = 1e-3  # γ = a3 · 1e-3 (wear is linear in γ): the pressure barely redistributes
    sample = np.linspace(0.0, np.pi / 2, 19)
    fit = fit_limit(sample, jacobs_model(sample, a1, a2)[0], "fourier", terms=4, p=0.0)
    fine = np.linspace(0.0, np.pi / 2, 91)
    law_error = np.max(np.abs(point_rule(fit.law, fine).t_n / jacobs_model(fine, a1, a2)[0] - 1.0))
    assert law_error < 0.035
    friction = dict(fit.table)
    friction["a"] = [float(x) for x in friction["a"]]
    stroke, steps = 0.12, 16
    betas = np.linspace(0.0, np.pi / 2, 5)
    t_n, rates = [], []
    for beta in betas:
        folder = out_dir / f"beta{beta:.3f}"
        scene = block_scene(beta, stroke, a3 * RATE_UNIT, q, steps=steps, friction=friction)
        run_scene(scene, folder, write=False)
        h = history(folder)
        direction = np.array([np.cos(beta), np.sin(beta)])
        ft = np.array([h["Ft1"][-1], h["Ft2"][-1]])
        t_n.append(-(ft @ direction) / h["Fn"][-1])  # the plane's force on the block is −T
        rates.append(steady_rate(folder, stroke, steps).mean() / RATE_UNIT)
    t_n, rates = np.array(t_n), np.array(rates)
    np.testing.assert_allclose(t_n, point_rule(fit.law, betas).t_n, rtol=1e-6)
    measured = fit_wear(betas, rates, t_n)
    assert (measured.a3, measured.q) == pytest.approx((a3, q), rel=1e-6)
    _, jacobs_rate = jacobs_model(betas, a1, a2, a3, q)
    np.testing.assert_allclose(rates, jacobs_rate, rtol=q * law_error * 1.05)
    # across the quadrant the rate rises by ((a1 + a2)/a1)^q = 1.5 (Fig. 6); the fitted
    # law is not monotone in between (it wiggles where Jacobs' t_n is flat)
    growth = ((a1 + a2) / a1) ** q
    assert rates[-1] / rates[0] == pytest.approx(growth, rel=2 * q * law_error)
