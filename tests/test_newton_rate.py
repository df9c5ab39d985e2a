"""Newton with the consistent tangent converges quadratically (issue 3)."""

import numpy as np

from fefric.io.scene import scene_from_dict
from fefric.run import run_scene


def test_sliding_steps_converge_quadratically(tmp_path):
    scene = scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [6, 6, 3]},
            "friction": {
                "limit": "elliptic",
                "c1": 0.4,
                "c2": 0.2,
                "theta": 0.5,
                "potential": "elliptic",
                "p": 0.5,
            },
            "solver": {"tolerance": 1e-13},
            "load": [
                {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
                {"steps": 8, "displacement": [0.06, 0.02, -0.01]},
            ],
        }
    )
    summary = run_scene(scene, tmp_path, write=False)
    orders = []
    for history in summary.residual_histories[4:]:  # steady sliding
        r = np.asarray(history)
        # order from three successive residuals, above rounding: log(r2/r1) / log(r1/r0)
        for r0, r1, r2 in zip(r[:-2], r[1:-1], r[2:], strict=True):
            if r2 > 1e-14 and r0 < 1e-1:
                orders.append(np.log(r2 / r1) / np.log(r1 / r0))
    assert len(orders) >= 5, "too few iterations in the asymptotic range"
    assert np.median(orders) > 1.8, orders  # quadratic: order 2
