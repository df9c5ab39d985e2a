"""Rule evaluations per second: ``point_rule`` on 10⁶ slip directions, per law and route.

"closed": the paper's closed form (where it has one; the asperity model's own explicit
rule (11) / (8)–(9)); "general": the inverse of eqn (29) by safeguarded Newton
(``fefric.laws._numerics.monotone_root``). Best of ``--repeat`` runs.

    python benchmarks/rule_throughput.py [--n 1000000] [--repeat 3]

writes results/bench/rule_throughput.csv.
"""

import argparse
import csv
import os
import platform
import time
from pathlib import Path

import numpy as np

from fefric.laws import law_from_table, point_rule

LAWS = {
    "coulomb": {"limit": "coulomb", "mu": 0.3},
    "elliptic (45)": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": 0.5},
    "superelliptic assoc. (63)": {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 4.0},
    "superelliptic ell. pot. (65)": {
        "limit": "superelliptic",
        "c1": 0.4,
        "c2": 0.2,
        "n": 4.0,
        "potential": "elliptic",
        "p": 0.5,
    },
    "fourier power (70)": {
        "limit": "fourier",
        "a": [2.0, 0.0, 0.5],
        "potential": "power",
        "p": 0.15,
    },
    "elliptic power (67)": {
        "limit": "elliptic",
        "c1": 0.4,
        "c2": 0.2,
        "potential": "power",
        "p": 0.5,
    },
    "asperity sym. (11)": {"limit": "asperity", "mu": 0.3, "phi": 0.5},
    "asperity asym. (8)-(9)": {"limit": "asperity", "mu": 0.3, "phi1": 0.5, "phi2": 0.2},
}


def _time(fun, repeat):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fun()
        best = min(best, time.perf_counter() - start)
    return best


def run(n=1_000_000, repeat=3, seed=0):
    """[(law, route, seconds, evaluations per second)] on n random slip directions."""
    beta = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, n)
    rows = []
    for name, table in LAWS.items():
        law = law_from_table(table)
        has_closed = getattr(law, "closed_form", None) is not None
        routes = (["closed"] if has_closed else []) + ["general"]
        if name.startswith("asperity asym"):
            routes = ["closed"]  # the two-face rule is explicit in β; no other route
        for route in routes:
            method = "auto" if name.startswith("asperity") and route == "closed" else route
            seconds = _time(lambda law=law, method=method: point_rule(law, beta, method), repeat)
            rows.append((name, route, seconds, n / seconds))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", default="results/bench/rule_throughput.csv")
    args = parser.parse_args()
    rows = run(args.n, args.repeat)
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, n = {args.n}")
    print(f"{'law':32s} {'route':8s} {'seconds':>9s} {'evals/s':>12s}")
    for name, route, seconds, rate in rows:
        print(f"{name:32s} {route:8s} {seconds:9.3f} {rate:12.3e}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(["law", "route", "n", "seconds", "evals_per_second"])
        for name, route, seconds, rate in rows:
            writer.writerow([name, route, args.n, f"{seconds:.6g}", f"{rate:.6g}"])
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
