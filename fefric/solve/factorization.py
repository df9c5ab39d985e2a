"""Sparse direct factorizations behind one interface: MKL PARDISO or SuperLU.

``factorize(A, symmetric, backend)`` returns a factor with ``.solve(b)`` (``b`` of shape
(n,) or (n, k)), ``.n`` and ``.backend``. ``backend`` is a setting, never a global:
"pardiso" (MKL's PARDISO, the fastest here: BENCHMARKS.md), "superlu" (scipy's), or
"auto" (PARDISO where MKL is installed, the default on x86-64, else SuperLU).

:class:`Refactorization` factors matrices of one sparsity pattern again and again (the
Newton Jacobian J = K̄ + P K_c Pᵀ, whose pattern does not change): PARDISO analyses the
pattern once and refactors numerically after that.

PARDISO is called through ctypes from MKL's runtime library ``mkl_rt`` (the ``mkl``
wheel), loaded once per process.
"""

import ctypes
import ctypes.util
import functools
import glob
import os
import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ConvergenceError
from ..machine import processors

__all__ = [
    "BACKENDS",
    "pardiso_available",
    "resolve_backend",
    "factorize",
    "SuperLUFactor",
    "PardisoFactor",
    "PardisoSession",
    "PardisoError",
    "Refactorization",
    "factor_cost",
    "factor_memory",
    "factor_threads",
]

BACKENDS = ("auto", "pardiso", "superlu")
#: mkl_rt's LP64 interface layer (``MKL_INTERFACE_LP64``: 32-bit integers)
_MKL_INTERFACE_LP64 = 0
#: PARDISO's error of a factorization that does not fit in memory
_PARDISO_OUT_OF_MEMORY = -2


def _mkl_candidates():
    """Paths where pip, conda or the system put MKL's runtime library."""
    found = []
    for prefix in dict.fromkeys([sys.prefix, sys.base_prefix]):
        for pattern in ("lib/libmkl_rt.so*", "lib/libmkl_rt*.dylib", "Library/bin/mkl_rt*.dll"):
            found += sorted(glob.glob(os.path.join(prefix, pattern)), key=len)
    system = ctypes.util.find_library("mkl_rt")
    return found + ([system] if system else [])


@functools.cache
def _pardiso_function():
    """MKL's ``pardiso`` as a ctypes function, or None without MKL.

    Its integers are 32-bit (LP64): the interface layer is set so before MKL runs, since
    ``MKL_INTERFACE_LAYER=ILP64`` in the environment would have mkl_rt read them as 64-bit
    (every call then fails)."""
    for path in _mkl_candidates():
        try:
            library = ctypes.CDLL(path)
            function = library.pardiso
        except (OSError, AttributeError):
            continue
        library.MKL_Set_Interface_Layer(ctypes.c_int(_MKL_INTERFACE_LP64))
        _bound_mkl_threads()
        i32 = ctypes.POINTER(ctypes.c_int32)
        function.argtypes = [ctypes.POINTER(ctypes.c_int64)] + [i32] * 5 + [ctypes.c_void_p]
        function.argtypes += [i32] * 6 + [ctypes.c_void_p] * 2 + [i32]
        function.restype = None
        return function
    return None


def _threads_set(name):
    """The thread count the environment variable ``name`` sets (None: unset or no count)."""
    value = os.environ.get(name, "").strip()
    return int(value) if value.isdigit() else None


def factor_threads():
    """The threads a factorization takes: ``MKL_NUM_THREADS``, else ``OMP_NUM_THREADS``
    (MKL's order), else every processor this process may use; at most those. PARDISO
    takes them (MKL's own rule), and so does a large dense LU of the contact Jacobian
    (:mod:`fefric.solve.jacobian_bases`); a sweep's workers set them to 1."""
    cores = processors()
    for name in ("MKL_NUM_THREADS", "OMP_NUM_THREADS"):
        threads = _threads_set(name)
        if threads is not None and threads >= 1:
            return min(threads, cores)
    return cores


def _bound_mkl_threads():
    """MKL's OpenMP runtime starts as many threads as ``OMP_NUM_THREADS`` (or
    ``MKL_NUM_THREADS``) says: 2³¹ − 1 takes gigabytes of memory for them, then
    segfaults. A number above the processors this process may use is cut to them, in
    this process's environment, before the runtime reads it (more threads than
    processors would only share them)."""
    cores = processors()
    for name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        threads = _threads_set(name)
        if threads is not None and threads > cores:
            os.environ[name] = str(cores)


def pardiso_available():
    """True if MKL PARDISO can be used (the ``mkl`` package, installed by default on
    x86-64)."""
    return _pardiso_function() is not None


def resolve_backend(backend):
    """ "pardiso" or "superlu" for a ``backend`` of :data:`BACKENDS`."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "pardiso" and not pardiso_available():
        raise ImportError('solver.backend = "pardiso" needs MKL: pip install mkl')
    if backend == "auto":
        return "pardiso" if pardiso_available() else "superlu"
    return backend


class SuperLUFactor:
    """A SuperLU factorization (scipy). For symmetric matrices the ordering is
    minimum degree on A^T + A with diagonal pivoting preferred (SymmetricMode)."""

    backend = "superlu"

    def __init__(self, A, symmetric=False):
        A = sp.csc_matrix(A)
        self.n = A.shape[0]
        if symmetric:
            self._lu = spla.splu(
                A,
                permc_spec="MMD_AT_PLUS_A",
                diag_pivot_thresh=0.0,
                options=dict(SymmetricMode=True),
            )
        else:
            self._lu = spla.splu(A)
        self.factor_nonzeros = self._lu.L.nnz + self._lu.U.nnz

    def solve(self, b):
        """Solve ``A x = b``; ``b`` of shape (n,) or (n, k)."""
        return self._lu.solve(np.asarray(b, dtype=float))


class PardisoError(RuntimeError):
    """A PARDISO phase failed (a singular or indefinite matrix, mostly); one that runs
    out of memory is a :class:`~fefric.errors.ConvergenceError` saying so instead."""


class PardisoSession:
    """One MKL PARDISO handle for matrices of one pattern: phases 11 (analysis), 22
    (numerical factorization), 33 (solve), −1 (release, on deletion).

    ``mtype`` 2 (symmetric positive definite, Cholesky), −2 (symmetric indefinite) or 11
    (real nonsymmetric); symmetric types take the upper triangle of ``A``."""

    def __init__(self, A, mtype):
        self.fn = _pardiso_function()
        if self.fn is None:
            raise ImportError("PARDISO needs MKL: pip install mkl")
        self.mtype = mtype
        A = sp.csr_matrix(A, dtype=float)
        if mtype in (2, -2):
            A = sp.triu(A, format="csr")
        A.sort_indices()
        if not np.all(np.diff(A.indptr)):
            raise ValueError("matrix has an empty row (singular)")
        self.A = A
        self.n = A.shape[0]
        self.ia = A.indptr.astype(np.int32)
        self.ja = A.indices.astype(np.int32)
        self.pt = np.zeros(64, dtype=np.int64)
        self.iparm = np.zeros(64, dtype=np.int32)
        self.iparm[0] = 1  # no solver defaults: set what we use
        self.iparm[1] = 3  # parallel nested dissection (METIS)
        self.iparm[7] = 2  # max. iterative refinement steps
        self.iparm[9] = 13 if mtype == 11 else 8  # pivot perturbation 1e-13 / 1e-8
        self.iparm[10] = 1 if mtype == 11 else 0  # scaling
        self.iparm[12] = 1 if mtype == 11 else 0  # weighted matching
        self.iparm[17] = -1  # report the nonzeros of the factors
        self.iparm[18] = -1  # and the flops of the factorization
        self.iparm[34] = 1  # zero-based indexing
        self.perm = np.zeros(self.n, dtype=np.int32)

    def call(self, phase, b=None, x=None, nrhs=1):
        i32 = ctypes.POINTER(ctypes.c_int32)
        b = np.zeros(1) if b is None else b
        x = np.zeros(1) if x is None else x
        err = ctypes.c_int32(0)
        self.fn(
            self.pt.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)),
            ctypes.byref(ctypes.c_int32(1)),
            ctypes.byref(ctypes.c_int32(1)),
            ctypes.byref(ctypes.c_int32(self.mtype)),
            ctypes.byref(ctypes.c_int32(phase)),
            ctypes.byref(ctypes.c_int32(self.n)),
            self.A.data.ctypes.data,
            self.ia.ctypes.data_as(i32),
            self.ja.ctypes.data_as(i32),
            self.perm.ctypes.data_as(i32),
            ctypes.byref(ctypes.c_int32(nrhs)),
            self.iparm.ctypes.data_as(i32),
            ctypes.byref(ctypes.c_int32(0)),
            b.ctypes.data,
            x.ctypes.data,
            ctypes.byref(err),
        )
        if err.value == _PARDISO_OUT_OF_MEMORY:
            raise ConvergenceError(
                f"the factorization of {self.n} equations does not fit in memory "
                f"(PARDISO phase {phase}: not enough memory)"
            )
        if err.value != 0:
            raise PardisoError(f"PARDISO phase {phase} failed with error {err.value}")

    def set_values(self, A):
        """New values of the same pattern (upper triangle for symmetric types); a matrix
        already in this form (sorted CSR, the same index arrays' values) is copied into
        the session's data without building its pattern again."""
        if not (sp.isspmatrix_csr(A) and A.nnz == self.A.nnz and A.has_sorted_indices):
            A = sp.csr_matrix(A, dtype=float)
            if self.mtype in (2, -2):
                A = sp.triu(A, format="csr")
            A.sort_indices()
        if not (
            A.nnz == self.A.nnz
            and np.array_equal(A.indptr, self.A.indptr)
            and np.array_equal(A.indices, self.A.indices)
        ):
            raise ValueError("the pattern changed")
        self.A.data[:] = A.data

    def solve(self, b):
        """Solve with the current factorization; ``b`` of shape (n,) or (n, k)."""
        b = np.asarray(b, dtype=float)
        nrhs = 1 if b.ndim == 1 else b.shape[1]
        bf = np.array(b, order="F")  # a copy: PARDISO gets a buffer of its own
        x = np.zeros_like(bf, order="F")
        self.call(33, bf, x, nrhs)
        return np.ascontiguousarray(x)

    @property
    def factor_nonzeros(self):
        return int(self.iparm[17])

    @property
    def factor_flops(self):
        """Floating-point operations of the factorization (after the analysis)."""
        return 1e6 * float(self.iparm[18])

    def __del__(self):
        try:
            if self.pt.any():
                self.call(-1)
        except Exception:
            pass


class PardisoFactor:
    """An MKL PARDISO factorization (real nonsymmetric, or symmetric: Cholesky first,
    Bunch–Kaufman when ``A`` is not positive definite)."""

    backend = "pardiso"

    def __init__(self, A, symmetric=False):
        if symmetric:
            # Cholesky (the elastic stiffness + springs is positive definite) is faster to
            # factor and to solve than Bunch–Kaufman with refinement; it needs no refinement
            try:
                self._p = PardisoSession(A, 2)
                self._p.iparm[7] = 0
                self._p.call(12)
            except PardisoError:  # not positive definite (PARDISO error -4)
                self._p = PardisoSession(A, -2)
                self._p.call(12)
        else:
            self._p = PardisoSession(A, 11)
            self._p.call(12)
        self.n = self._p.n
        self.factor_nonzeros = self._p.factor_nonzeros

    def solve(self, b):
        """Solve ``A x = b``; ``b`` of shape (n,) or (n, k)."""
        return self._p.solve(b)


def factorize(A, symmetric=False, backend="auto"):
    """Factorize a square sparse matrix.

    Parameters
    ----------
    A : sparse matrix (n, n)
    symmetric : bool
        ``A`` is symmetric (enables a symmetric ordering / factorization).
    backend : {"auto", "pardiso", "superlu"}

    Returns
    -------
    SuperLUFactor or PardisoFactor
        With ``.solve(b)``, ``.n``, ``.backend`` and ``.factor_nonzeros``.

    Examples
    --------
    >>> A = sp.csr_matrix([[4.0, 1.0], [1.0, 3.0]])
    >>> factorize(A, symmetric=True, backend="superlu").solve([1.0, 2.0]).round(6).tolist()
    [0.090909, 0.636364]
    """
    if resolve_backend(backend) == "pardiso":
        return PardisoFactor(A, symmetric)
    return SuperLUFactor(A, symmetric)


class Refactorization:
    """Factorizations of matrices that share one sparsity pattern.

    With PARDISO the pattern is analysed (ordering, symbolic factorization) on the first
    call and each later :meth:`factor` is numerical only; SuperLU factors afresh. A
    symmetric pattern whose matrices are positive definite is factored by Cholesky.

    Examples
    --------
    >>> A = sp.csr_matrix([[4.0, 1.0], [1.0, 3.0]])
    >>> r = Refactorization(symmetric=False, backend="superlu")
    >>> r.factor(A).solve([1.0, 2.0]).round(6).tolist()
    [0.090909, 0.636364]
    >>> r.factor(2 * A).solve([1.0, 2.0]).round(6).tolist()
    [0.045455, 0.318182]
    """

    def __init__(self, symmetric=False, backend="auto"):
        self.symmetric = symmetric
        self.backend = resolve_backend(backend)
        self._session = None
        self.factorizations = 0

    def factor(self, A):
        """Factor ``A`` (same pattern as the earlier calls); returns an object with
        ``.solve(b)`` valid until the next call. A symmetric matrix that is not positive
        definite (semidefinite: a rigid motion nothing holds) is factored as indefinite
        from then on."""
        self.factorizations += 1
        if self.backend == "superlu":
            return SuperLUFactor(A, self.symmetric)
        if self._session is None:
            self._session = self._analyse(A, 2 if self.symmetric else 11)
        else:
            self._session.set_values(A)
        try:
            self._session.call(22)
        except PardisoError:
            if self._session.mtype != 2:
                raise
            self._session = self._analyse(A, -2)
            self._session.call(22)
        return self._session

    @staticmethod
    def _analyse(A, mtype):
        session = PardisoSession(A, mtype)
        if mtype == 2:
            session.iparm[7] = 0  # Cholesky needs no refinement
        session.call(11)
        return session

    @property
    def factor_nonzeros(self):
        """Nonzeros of the last factors (PARDISO) or None."""
        return None if self._session is None else self._session.factor_nonzeros


def factor_cost(A, symmetric):
    """(bytes, flops) PARDISO needs to factor ``A`` (Cholesky if ``symmetric``, else LU)
    and solve with it: its own estimates from the analysis phase (ordering and symbolic
    factorization, a fraction of the cost of the factorization), or None without MKL."""
    if not pardiso_available():
        return None
    session = PardisoSession(A, 2 if symmetric else 11)
    session.call(11)
    kilobytes = max(int(session.iparm[14]), int(session.iparm[15]) + int(session.iparm[16]))
    return 1024.0 * kilobytes, session.factor_flops


def factor_memory(A, symmetric):
    """Bytes of :func:`factor_cost`, or None without MKL."""
    cost = factor_cost(A, symmetric)
    return None if cost is None else cost[0]
