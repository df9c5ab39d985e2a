"""Sparse factorizations behind one interface (fefric.solve.factorization)."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fefric.fem import ConstrainedSystem, box_mesh, stiffness_matrix
from fefric.solve.factorization import (
    BACKENDS,
    Refactorization,
    factorize,
    pardiso_available,
    resolve_backend,
)

needs_pardiso = pytest.mark.skipif(not pardiso_available(), reason="MKL not installed")
BACKEND_PARAMS = ["superlu", pytest.param("pardiso", marks=needs_pardiso)]


def block_system(cells=(4, 4, 3), modes=("displacement",) * 3, springs=0.0):
    """Reduced stiffness of a hex block and its contact (bottom) DOFs; ``springs`` > 0
    adds springs on the contact DOFs (they hold a block whose top is not prescribed)."""
    bm = box_mesh([1.0, 1.0, 0.5], list(cells), "hex1")
    K = stiffness_matrix(bm, 1.0, 0.3)
    cs = ConstrainedSystem(K, 3, bm.loaded_nodes, modes)
    contact = cs.reduced_index((3 * bm.contact_nodes[:, None] + np.arange(3)).ravel())
    n = cs.nz
    P = sp.csr_matrix((np.full(len(contact), springs), (contact, contact)), shape=(n, n))
    return (cs.reduced_stiffness + P).tocsr(), contact


def nonsymmetric(A, seed=1):
    """A plus a small nonsymmetric perturbation, like a friction tangent."""
    n = A.shape[0]
    return (A + sp.random(n, n, density=1e-3, random_state=seed) * 0.01).tocsr()


@pytest.mark.parametrize("backend", BACKEND_PARAMS)
@pytest.mark.parametrize("symmetric", [False, True])
def test_factorize_solves_like_spsolve(backend, symmetric):
    A, _ = block_system(modes=("force", "free", "displacement"), springs=2.0)
    if not symmetric:
        A = nonsymmetric(A)
    f = factorize(A, symmetric=symmetric, backend=backend)
    assert f.n == A.shape[0] and f.backend == backend and f.factor_nonzeros > A.nnz / 2
    rng = np.random.default_rng(0)
    b = rng.normal(size=A.shape[0])
    ref = spla.spsolve(A.tocsc(), b)
    assert np.allclose(f.solve(b), ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())
    B = rng.normal(size=(A.shape[0], 3))
    X = f.solve(B)
    assert X.shape == B.shape
    assert np.abs(A @ X - B).max() <= 1e-9 * np.abs(B).max()


def test_auto_and_bad_backend():
    A = sp.csr_matrix(np.array([[2.0, 1.0], [1.0, 2.0]]))
    f = factorize(A, symmetric=True)
    assert f.backend == ("pardiso" if pardiso_available() else "superlu")
    assert resolve_backend("auto") == f.backend
    assert np.allclose(f.solve(np.array([3.0, 3.0])), [1.0, 1.0])
    assert BACKENDS == ("auto", "pardiso", "superlu")
    with pytest.raises(ValueError, match="backend must be one of"):
        factorize(A, backend="mumps")


@pytest.mark.parametrize("backend", BACKEND_PARAMS)
@pytest.mark.parametrize("symmetric", [False, True])
def test_refactorization_of_one_pattern(backend, symmetric):
    """Matrices of one pattern, factored in turn: each solve is that of its own matrix
    (PARDISO analyses the pattern once and refactors numerically)."""
    A, contact = block_system(cells=(3, 3, 2), springs=1.0)
    if not symmetric:
        A = nonsymmetric(A)
    r = Refactorization(symmetric=symmetric, backend=backend)
    rng = np.random.default_rng(4)
    b = rng.normal(size=A.shape[0])
    for scale in (1.0, 3.0, 0.5):
        M = A.copy()
        M.data = M.data * scale
        M.setdiag(M.diagonal() + scale)  # a change of the values, not of the pattern
        x = r.factor(M).solve(b)
        assert np.abs(M @ x - b).max() <= 1e-10 * np.abs(b).max()
    assert r.factorizations == 3


@needs_pardiso
def test_refactorization_refuses_another_pattern():
    A, _ = block_system(cells=(2, 2, 2), springs=1.0)
    r = Refactorization(symmetric=True, backend="pardiso")
    r.factor(A)
    B = A.tolil()
    B[0, A.shape[0] - 1] = B[A.shape[0] - 1, 0] = 1e-3  # a new entry
    with pytest.raises(ValueError, match="pattern changed"):
        r.factor(B.tocsr())


_FACTOR_IN_A_CHILD = """
import sys
import numpy as np
from test_solve_factorization import block_system
from fefric.solve.factorization import factorize
A, _ = block_system(cells=(4, 4, 2), springs=1.0)
for symmetric in (True, False):
    x = factorize(A, symmetric=symmetric, backend="pardiso").solve(np.ones(A.shape[0]))
    print(np.abs(A @ x - 1.0).max())
"""


def _child(environment):
    """Factor and solve in a new process with ``environment`` added."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = {**os.environ, **environment, "PYTHONPATH": str(Path(__file__).parent)}
    return subprocess.run(
        [sys.executable, "-c", _FACTOR_IN_A_CHILD],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )


@needs_pardiso
def test_pardiso_takes_32_bit_integers_whatever_the_interface_layer_of_the_environment():
    """``MKL_INTERFACE_LAYER=ILP64`` would have mkl_rt read fefric's 32-bit integers as
    64-bit ones (every call failed): the interface layer is set to LP64 before MKL runs."""
    proc = _child({"MKL_INTERFACE_LAYER": "ILP64"})
    assert proc.returncode == 0, proc.stderr
    assert max(float(line) for line in proc.stdout.split()) < 1e-10


@needs_pardiso
def test_an_absurd_number_of_threads_is_cut_to_the_processors():
    """``OMP_NUM_THREADS=2147483647``: MKL's OpenMP runtime took gigabytes for the threads
    and segfaulted; fefric cuts the number to the processors it may use before MKL reads
    it."""
    proc = _child({"OMP_NUM_THREADS": "2147483647"})
    assert proc.returncode == 0, proc.stderr
    assert max(float(line) for line in proc.stdout.split()) < 1e-10


@needs_pardiso
@pytest.mark.parametrize("path", ["condensed", "sparse"])
def test_a_factorization_out_of_memory_is_one_line_saying_so(path, tmp_path, monkeypatch, capsys):
    """PARDISO reporting that its factor does not fit (error -2, as under ``ulimit -v``),
    in the Schur session of the condensed path or in a factorization of the sparse
    path's J: exit 3, one line saying that it does not fit (not a traceback, not a
    Newton that did not converge after its step cuts)."""
    import fefric.solve.factorization as factorization
    from fefric.cli import main

    real_init = factorization.PardisoSession.__init__

    def out_of_memory(self, A, mtype):
        real_init(self, A, mtype)
        real = self.fn

        def fn(*args):
            real(*args)
            if args[4]._obj.value in (12, 22):  # a numerical factorization
                args[-1]._obj.value = -2

        self.fn = fn

    monkeypatch.setattr(factorization.PardisoSession, "__init__", out_of_memory)
    scene = tmp_path / "scene.toml"
    scene.write_text(
        f'[mesh]\ncells = [4, 4, 2]\n[solver]\nlinear = "{path}"\nbackend = "pardiso"\n'
        "[[load]]\nsteps = 1\ndisplacement = [0.0, 0.0, -0.01]\n"
    )
    assert main(["run", str(scene), "--out", str(tmp_path / "out"), "--quiet"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert "equations does not fit in memory (PARDISO phase" in err and "step cuts" not in err
