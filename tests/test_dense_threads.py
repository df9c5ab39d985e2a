"""The threads of the dense contact Jacobian's factorization (jacobian_bases.dense_threads).

A large dense J is factored on the factorization threads (MKL_NUM_THREADS, else
OMP_NUM_THREADS, else the processors), a small one on the run's; the threaded
factorization solves J x = r as the single-threaded one does, to rounding."""

import numpy as np
import pytest
from threadpoolctl import threadpool_info

from fefric.machine import processors
from fefric.solve import jacobian_bases
from fefric.solve.factorization import factor_threads
from fefric.solve.jacobian_bases import THREADED_ORDER, DenseBase, dense_threads


def _openblas_threads():
    return {i["num_threads"] for i in threadpool_info() if i["internal_api"] == "openblas"}


@pytest.mark.parametrize(
    "env, expected",
    [
        ({"MKL_NUM_THREADS": "1", "OMP_NUM_THREADS": "2"}, 1),  # MKL's own first
        ({"OMP_NUM_THREADS": "1"}, 1),
        ({"MKL_NUM_THREADS": "100000"}, None),  # at most the processors
        ({}, None),
    ],
)
def test_factor_threads_follow_mkls_rule(monkeypatch, env, expected):
    for name in ("MKL_NUM_THREADS", "OMP_NUM_THREADS"):
        monkeypatch.delenv(name, raising=False)
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    assert factor_threads() == (processors() if expected is None else expected)


def test_a_large_dense_jacobian_takes_the_factorization_threads(monkeypatch):
    """Within the block OpenBLAS runs factor_threads() threads from THREADED_ORDER on,
    and the run's below; after it, the run's again."""
    if not _openblas_threads():
        pytest.skip("numpy and scipy are not linked to OpenBLAS here")
    monkeypatch.setattr(jacobian_bases, "factor_threads", lambda: 2)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        with dense_threads(THREADED_ORDER):
            assert _openblas_threads() == {2}
        assert _openblas_threads() == {1}
        with dense_threads(THREADED_ORDER - 1):
            assert _openblas_threads() == {1}


def test_the_threaded_factorization_solves_as_the_single_threaded_one(monkeypatch):
    """J = H + P K_c Pᵀ at THREADED_ORDER contact DOFs (H symmetric positive definite,
    nonsymmetric slip-like blocks): both factorizations give x with a residual at
    rounding, and the same x to 1e-10."""
    rng = np.random.default_rng(3)
    n, dim = THREADED_ORDER, 3
    a = rng.standard_normal((n, n))
    schur = a @ a.T / n + np.eye(n)
    blocks = rng.standard_normal((n // dim, dim, dim))
    base = DenseBase(schur, dim)
    r = rng.standard_normal(n)
    solutions = []
    for threads in (1, 2):
        monkeypatch.setattr(jacobian_bases, "factor_threads", lambda t=threads: t)
        x = base.factor(blocks).solve(r)
        assert np.linalg.norm(base.product(blocks, x) - r) <= 1e-12 * np.linalg.norm(r)
        solutions.append(x)
    np.testing.assert_allclose(
        solutions[1], solutions[0], rtol=0, atol=1e-10 * np.abs(solutions[0]).max()
    )


def test_the_kept_dense_factorizations_fit_the_memory_left():
    """As many n × n factorizations as fit in DENSE_KEPT_BYTES and in DENSE_KEPT_SHARE of
    the memory given, never none: at 10,443 contact DOFs (0.81 GiB each) 4 with 16 GiB
    left, 2 with 8 GiB, 1 with 2 GiB (and with less)."""
    from fefric.solve.jacobian_bases import DENSE_KEPT_BYTES, DENSE_KEPT_SHARE, dense_capacity

    gib = 2.0**30
    each = 8.0 * 10443**2
    for memory, expected in ((16 * gib, 4), (8 * gib, 2), (2 * gib, 1), (0.1 * gib, 1)):
        assert dense_capacity(10443, memory) == expected
        assert expected == 1 or expected * each <= min(DENSE_KEPT_BYTES, DENSE_KEPT_SHARE * memory)
    assert dense_capacity(10443, 1e15) == int(DENSE_KEPT_BYTES // each)
