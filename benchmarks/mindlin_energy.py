"""Why the sphere's energy per cycle misses Mindlin–Deresiewicz (issue 21).

Measurements of the loop energy W of ``examples/mindlin_3d.py`` against
Mindlin–Deresiewicz's closed form W_MD(x) (x = Q*/μP), each a row of
results/bench/mindlin_energy.csv (``kind``: fe, fe-frictionless-press, bem, bem-coupled,
bem-uncoupled):

* ``bem``: Mindlin's approximation. An elastic half-space under the Hertz pressure
  (fixed: no normal–tangential coupling), n × n square cells over the contact's square
  (each cell's pressure its mean over the cell), uniform tractions per cell with
  Cerruti's exact rectangle integrals (applied by FFT), sheared to Q* and cycled
  Q* → −Q* → Q* (16 + 32 + 32 steps), each step's tractions the minimiser of the
  complementary energy over |τ| ≤ μp (FISTA) at the rigid shift Δδ that carries Q
  (secant). ``exact``: Coulomb's slip-direction condition in 2D; ``mindlin``: traction
  and slip along x alone (Mindlin's assumption: the check that the grid converges to
  W_MD). Per row: W_exact / W_MD − 1 (``W_error``), W_mindlin / W_MD − 1
  (``W_error_mindlin``: the grid's own error) and W_exact / W_mindlin − 1
  (``approximation``: the error of Mindlin's assumption, free of the FE mesh);
  ``a_over_h`` is n/2, the cells per contact radius.
* ``coupled``: the normal–tangential coupling. The same half-space with the pressure
  solved too (the press by the example's ramp, friction on or off during it) and the
  coupling through (1 − 2ν) in both directions (Boussinesq's and Cerruti's); W against
  the uncoupled model on the same grid.
* ``fe``: the FE case of ``mindlin_3d.run_case`` (sphere cap, E = 1, a = 0.1, linear
  tets, the press, Q raised to Q* and cycled) at a changed ν, μ, cap height H and
  sphere radius R (a/R = 0.1 … 0.0125; P is Hertz's load for a = 0.1 at that ν and R).
  Per row: W / W_MD − 1, also with the FE's contact radius at Q* (√(A/π): ``a_fe``)
  and with Hertz's a fitted to the press's nodal pressures (``a_fit``), the stick
  zone's extents at Q*, the slip and traction directions of the slipping nodes, and
  the radial friction traction the press locks in (over μp, on two rings).
  ``one --case NU MU A_H X [H [R [PRESS_FRICTION]]]`` runs a single FE row (the last
  flag 0: a frictionless press, ``friction = false``); ``press --case NU MU A_H
  [R]`` the FE press alone and prints the radial friction it locks in.

Run (from the repository root)::

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/mindlin_energy.py bem [--quick]
    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/mindlin_energy.py coupled [--quick]
    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/mindlin_energy.py fe [--quick]
    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/mindlin_energy.py one --case \
        0.45 0.3 10 0.5 0.5 4

Wall times measured at a load of 2–6 on 2 cores: ``bem`` runs BEM_CASES (n = 24, 40, 64
and 96) in 45 minutes (``--quick``, n = 24: 2 minutes); ``coupled`` runs COUPLED_CASES
in 7 minutes (``--quick``: the first three; ``--quick --n 40``: 8 minutes; ``--case NU MU
X [COUPLED [FRICTIONAL_PRESS]]``: one row); ``fe`` runs
FE_CASES in about 35 minutes (``--quick``: the a/h = 5 rows, seconds).
"""

import argparse
import csv
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
from _common import RESULTS, table  # noqa: E402  (benchmarks/_common.py)

sys.path.insert(0, str(ROOT / "examples"))  # examples/hertz_3d.py, not benchmarks/hertz_3d.py
import hertz_3d  # noqa: E402
import mindlin_3d  # noqa: E402

R, E, A = hertz_3d.R, hertz_3d.E, hertz_3d.A
CSV = RESULTS / "mindlin_energy.csv"
COLUMNS = [
    "kind", "element", "size_far", "fine_radius", "nu", "mu", "a_over_h", "height", "a_over_R",
    "x", "W", "W_MD", "W_error",
    "W_error_fe_a", "a_fe", "P_fe", "stick_x", "stick_y", "c_theory", "slip_dev_mean_deg",
    "slip_dev_sin2_deg", "trac_dev_mean_deg", "W_error_mindlin", "approximation",
    "a_fit", "W_error_fit_a", "loop_area_ratio", "p_scatter", "press_qr_mid", "press_qr_edge",
    "newton_max", "seconds", "commit", "load",
]  # fmt: skip

#: (ν, x, n) of the BEM rows (n cells across the contact's diameter), coarse grids first
BEM_CASES = [(nu, x, n) for n in (24, 40, 64) for nu in (0.45, 0.3, 0.1, 0.0)
             for x in (0.2, 0.5, 0.8)] + [(0.45, x, 96) for x in (0.2, 0.5, 0.8)]  # fmt: skip
#: (ν, μ, x, coupled, frictional press) of the coupled BEM rows
COUPLED_CASES = [
    (0.45, 0.3, 0.5, False, True), (0.45, 0.3, 0.5, True, True), (0.45, 0.3, 0.5, True, False),
    (0.45, 1.0, 0.5, True, True), (0.45, 0.3, 0.8, False, True), (0.45, 0.3, 0.8, True, True),
    (0.3, 0.3, 0.5, False, True), (0.3, 0.3, 0.5, True, True), (0.3, 1.0, 0.5, True, True),
    (0.3, 1.0, 0.5, True, False), (0.1, 0.3, 0.5, False, True), (0.1, 0.3, 0.5, True, True),
    (0.1, 1.0, 0.5, True, True), (0.1, 1.0, 0.5, True, False),
]  # fmt: skip
#: (ν, μ, a/h, x, H / R, R) of the FE rows: ν = 0.45, μ = 0.3 (the example's) or 1, the
#: sphere's radius R at a = 0.1 (a/R = 0.1 … 0.0125), the cap's height H, the mesh. The
#: a/h = 20 row of BENCHMARKS.md (1,100 s) is run alone: ``one --case 0.45 0.3 20 0.5 0.5 8``
FE_CASES = (
    [(0.45, 0.3, 5, 0.5, hr, r) for hr, r in ((0.5, 1), (1.0, 1), (0.5, 2))]
    + [(0.45, 0.3, ah, 0.5, 0.5, 1) for ah in (8, 10, 12, 14)]
    + [(0.45, 0.3, 10, 0.5, hr, r) for hr, r in ((1.0, 1), (0.25, 1), (0.5, 2), (0.5, 4), (0.5, 8))]
    + [(0.45, 0.3, 10, 0.8, 0.5, r) for r in (1, 4)]
    + [(0.45, 0.3, 14, 0.5, 0.5, r) for r in (4, 8)]
    + [(0.45, 0.3, ah, 0.5, 0.5, 8) for ah in (12, 17)]
    + [(0.45, 0.3, 14, 0.8, 0.5, 8)]
    + [(0.45, 1.0, 10, 0.5, 0.5, r) for r in (1, 4, 8)]
    + [(0.45, 1.0, 14, 0.5, 0.5, 8)]
)


def hertz_load(nu, radius=R):
    """Hertz's P for a = A on the sphere of ``radius`` at Poisson ratio ν."""
    return 4.0 * E / (1.0 - nu**2) * A**3 / (3.0 * radius)


def md_energy(x, nu, mu, P, a):
    """Mindlin–Deresiewicz's W per cycle of the FE's sphere (E = 1) at ν."""
    return mindlin_3d.mindlin_deresiewicz(x, mu, P, E / (2.0 * (1.0 + nu)), nu, a)


def fe_scene(nu, mu, a_over_h, x, height=0.5, steps=8, radius=R, press_friction=True,
             element="tet1", size_far=None, fine_radius=None):  # fmt: skip
    """``mindlin_3d.cycle_scene`` at ν, μ, the cap height H (in radii) and the sphere's
    radius: P for a = A at ν and that radius; ``press_friction`` False: a frictionless
    press; ``element`` (tet1 or hex2), ``size_far`` (None: R/4 scaled with the radius)
    and ``fine_radius`` (None: 1.5 a) of the mesh."""
    d = mindlin_3d.cycle_scene(x, a_over_h, steps, press_friction=press_friction, radius=radius)
    d["mesh"]["element"] = element
    if size_far is not None:
        d["mesh"]["size_far"] = size_far
    if fine_radius is not None:
        d["mesh"]["fine_radius"] = fine_radius
    scale = hertz_load(nu, radius) / mindlin_3d.normal_load(radius)
    d["material"]["nu"] = nu
    d["friction"]["mu"] = mu
    d["mesh"]["height"] = height * radius
    for segment in d["load"]:
        f = segment["force"]
        f[2] = f[2] * scale
        if f[0] != "free":
            f[0] = f[0] * scale * mu / mindlin_3d.MU
    return d


def _angle(v):
    return np.arctan2(v[:, 1], v[:, 0])


def _wrap(t):
    return (t + np.pi) % (2.0 * np.pi) - np.pi


def direction_deviation(points, vectors, load_angle):
    """Deviation (rad) of ``vectors`` from the line of the load, in (−π/2, π/2], and the
    amplitude of its fit A sin 2θ over the nodes' polar angle θ."""
    dev = _wrap(_angle(vectors) - load_angle)
    dev = np.where(dev > np.pi / 2, dev - np.pi, np.where(dev <= -np.pi / 2, dev + np.pi, dev))
    theta = np.arctan2(points[:, 1], points[:, 0])
    s = np.sin(2.0 * theta)
    amplitude = float(s @ dev / (s @ s)) if len(s) else float("nan")
    return dev, amplitude


def press_radial_traction(mesh, mu, a):
    """The mean radial friction traction over μp at the press's end, on the rings r/a in
    0.5–0.7 and 0.85–0.95 of the contact nodes of ``mesh`` (the friction the press locks
    in: the normal–tangential coupling)."""
    p = mesh.point_data["contact_pressure"]
    xy = mesh.points[:, :2]
    r = np.hypot(xy[:, 0], xy[:, 1])
    q_r = (mesh.point_data["contact_traction"][:, :2] * xy).sum(axis=1) / np.maximum(r, 1e-30)
    out = {}
    for name, lo, hi in (("press_qr_mid", 0.5, 0.7), ("press_qr_edge", 0.85, 0.95)):
        ring = (p > 0) & (r >= lo * a) & (r < hi * a)
        out[name] = float(np.mean(q_r[ring] / (mu * p[ring])))
    return out


def press_case(nu, mu, a_over_h, radius=R):
    """The FE press alone (the example's ramp, friction on) at (ν, μ, a/h, R): the
    radial friction it locks in (:func:`press_radial_traction`, rings of a = 0.1)."""
    import meshio

    from fefric.io.output import step_file
    from fefric.io.scene import scene_from_dict
    from fefric.run import run_scene

    d = fe_scene(nu, mu, a_over_h, 0.5, 0.5, 8, radius)
    d["load"] = d["load"][: len(hertz_3d.RAMP)]
    with tempfile.TemporaryDirectory() as out_dir:
        run_scene(scene_from_dict(d), out_dir, overwrite=True)
        mesh = meshio.read(Path(out_dir) / step_file(len(hertz_3d.RAMP)))
    row = {"kind": "fe-press", "nu": nu, "mu": mu, "a_over_h": a_over_h, "a_over_R": A / radius}
    return row | press_radial_traction(mesh, mu, A)


def fe_case(nu, mu, a_over_h, x, height=0.5, radius=R, press_friction=True, steps=8,
            out_dir=None, element="tet1", size_far=None, fine_radius=None):  # fmt: skip
    """One FE press, shear to Q* and cycle at (ν, μ, a/h, x, H, R, the press's friction
    1 or 0; the mesh's ``element``, ``size_far`` and ``fine_radius``, :func:`fe_scene`): a
    row of COLUMNS."""
    import meshio

    from fefric.io.history import read_history
    from fefric.io.output import step_file
    from fefric.io.scene import scene_from_dict
    from fefric.run import run_scene

    tmp = None
    if out_dir is None:
        tmp = tempfile.TemporaryDirectory()
        out_dir = tmp.name
    out_dir = Path(out_dir)
    t0 = time.perf_counter()
    scene = fe_scene(
        nu,
        mu,
        a_over_h,
        x,
        height,
        steps,
        radius,
        bool(press_friction),
        element,
        size_far,
        fine_radius,
    )
    summary = run_scene(scene_from_dict(scene),
                        out_dir, overwrite=True)  # fmt: skip
    seconds = time.perf_counter() - t0
    h = read_history(out_dir)
    press = len(hertz_3d.RAMP)
    start = press + steps  # Q*
    W = h["dissipated_energy"][-1] - h["dissipated_energy"][start - 1]
    P = hertz_load(nu, radius)
    W_MD = md_energy(x, nu, mu, P, A)
    a_fe = float(np.sqrt(h["contact_area"][start - 1] / np.pi))
    a0 = float(np.sqrt(h["contact_area"][press - 1] / np.pi))
    r_p, p_p = hertz_3d.profile(out_dir, press)
    a_fit, p0_fit = hertz_3d.hertz_fit(r_p, p_p)
    inner = p_p > 0.3 * p_p.max()  # the nodal pressures' scatter about the fitted profile
    fitted = p0_fit * np.sqrt(np.maximum(1.0 - (r_p[inner] / a_fit) ** 2, 0.0))
    scatter = float(np.sqrt(np.mean((p_p[inner] - fitted) ** 2)) / p0_fit)
    m0, m1 = (meshio.read(out_dir / step_file(k)) for k in (press, start))
    status, pts = m1.point_data["contact_status"], m1.points
    stick, slipping = status == 1, status == 2
    ds = (m1.point_data["slip"] - m0.point_data["slip"])[slipping][:, :2]
    dev, amp = direction_deviation(pts[slipping], ds, 0.0)
    trac = m1.point_data["contact_traction"][slipping][:, :2]
    tdev, _ = direction_deviation(pts[slipping], trac, 0.0)
    row = press_radial_traction(m0, mu, a_fit)
    row |= {
        "kind": "fe" if press_friction else "fe-frictionless-press",
        "element": element, "size_far": scene["mesh"]["size_far"],
        "fine_radius": scene["mesh"]["fine_radius"],
        "nu": nu, "mu": mu, "a_over_h": a_over_h, "height": height, "x": x,
        "a_over_R": A / radius,
        "W": float(W), "W_MD": W_MD, "W_error": W / W_MD - 1.0,
        "W_error_fe_a": W / (W_MD * A / a_fe) - 1.0,
        "a_fit": a_fit, "W_error_fit_a": W / (W_MD * A / a_fit) - 1.0,
        "p_scatter": scatter,
        "a_fe": a_fe, "a_fe_press": a0, "P_fe": float(abs(h["Fn"][start - 1])),
        "stick_x": float(np.abs(pts[stick, 0]).max()),
        "stick_y": float(np.abs(pts[stick, 1]).max()),
        "c_theory": A * (1.0 - x) ** (1 / 3),
        "slip_dev_mean_deg": float(np.degrees(np.abs(dev).mean())),
        "slip_dev_sin2_deg": float(np.degrees(amp)),
        "trac_dev_mean_deg": float(np.degrees(np.abs(tdev).mean())),
        "newton_max": int(np.max(summary.newton_iterations)),
        "seconds": seconds,
    }  # fmt: skip
    if tmp is not None:
        tmp.cleanup()
    return row


# --- the half-space boundary-element model (``bem``) ---


def _log_plus(a, b):
    """ln(a + sqrt(a²+b²)), stable for a < 0 (b ≠ 0)."""
    r = np.hypot(a, b)
    return np.where(a >= 0, np.log(np.maximum(a + r, 1e-300)), np.log(b * b) - np.log(r - a))


def _corner(f, x1, x2, y1, y2):
    return f(x2, y2) - f(x1, y2) - f(x2, y1) + f(x1, y1)


def cell_influence(X, Y, d, nu, G):
    """(C_xx, C_xy, C_yy): the surface displacement of a half-space at a point offset by
    −(X, Y) from the centre of a square cell of side d under a unit uniform tangential
    traction over the cell (Cerruti's point-force solution integrated exactly)."""
    x1, x2, y1, y2 = X - d / 2, X + d / 2, Y - d / 2, Y + d / 2
    I1 = _corner(lambda a, b: a * _log_plus(b, a) + b * _log_plus(a, b), x1, x2, y1, y2)
    Ixx = _corner(lambda a, b: b * _log_plus(a, b), x1, x2, y1, y2)
    Iyy = _corner(lambda a, b: a * _log_plus(b, a), x1, x2, y1, y2)
    Ixy = _corner(lambda a, b: -np.hypot(a, b), x1, x2, y1, y2)
    k = 1.0 / (2.0 * np.pi * G)
    return k * ((1 - nu) * I1 + nu * Ixx), k * nu * Ixy, k * ((1 - nu) * I1 + nu * Iyy)


def influence(xc, yc, d, nu, G):
    """(C_xx, C_xy, C_yy), dense: displacement at cell centres from unit uniform tractions
    over square cells of side d centred at (xc, yc) on a half-space (Cerruti)."""
    return cell_influence(xc[None, :] - xc[:, None], yc[None, :] - yc[:, None], d, nu, G)


class Grid:
    """n × n square cells over the contact's square [−a, a]²; the cells that carry the
    Hertz pressure p = √(1 − r²/a²) (p0 = 1), each with its mean over the cell (sub × sub
    points), so that the cells cut by the contact's edge carry their share of the load."""

    def __init__(self, n, a=1.0, sub=8):
        self.n, self.d = n, 2.0 * a / n
        c = -a + self.d * (np.arange(n) + 0.5)
        Xg, Yg = np.meshgrid(c, c, indexing="ij")
        s = (np.arange(sub) + 0.5) / sub - 0.5
        u, v = np.meshgrid(s, s, indexing="ij")
        xs, ys = Xg[..., None, None] + self.d * u, Yg[..., None, None] + self.d * v
        pbar = np.sqrt(np.maximum(1.0 - (xs**2 + ys**2) / a**2, 0.0)).mean(axis=(2, 3))
        self.mask = pbar > 0
        self.X, self.Y, self.p = Xg[self.mask], Yg[self.mask], pbar[self.mask]


class Operator:
    """τ (m × cells) ↦ the surface displacement at the cells' centres, the influence
    matrix applied by FFT (it is block Toeplitz on the grid); m = 1: x alone."""

    def __init__(self, grid, nu, G, m):
        n, d = grid.n, grid.d
        self.grid, self.m, self.size = grid, m, 2 * n
        k = np.arange(-(n - 1), n) * d
        KX, KY = np.meshgrid(k, k, indexing="ij")
        idx = np.arange(-(n - 1), n) % self.size
        self.F = []
        for K in cell_influence(KX, KY, d, nu, G):
            pad = np.zeros((self.size, self.size))
            pad[np.ix_(idx, idx)] = K
            self.F.append(np.fft.rfft2(pad))

    def __call__(self, t):
        g, M, n = self.grid, self.size, self.grid.n
        f = []
        for c in range(self.m):
            z = np.zeros((M, M))
            z[:n, :n][g.mask] = t[c]
            f.append(np.fft.rfft2(z))
        Fxx, Fxy, Fyy = self.F
        out = [Fxx * f[0]] if self.m == 1 else [Fxx * f[0] + Fxy * f[1], Fxy * f[0] + Fyy * f[1]]
        return np.array([np.fft.irfft2(o, s=(M, M))[:n, :n][g.mask] for o in out])

    def largest_eigenvalue(self, iterations=60):
        v = np.random.default_rng(0).random((self.m, len(self.grid.p)))
        lam = 0.0
        for _ in range(iterations):
            w = self(v)
            lam = float(np.linalg.norm(w))
            v = w / lam
        return lam


def _proj(tau, g):
    mag = np.linalg.norm(tau, axis=0)
    scale = np.where(mag > g, g / np.maximum(mag, 1e-300), 1.0)
    return tau * scale


def _min_step(apply, L, tau_o, g, ddelta, x0, tol, maxit=50000):
    """argmin ½ (τ−τ_o)ᵀ C (τ−τ_o) − Δδ Σ τ_x over |τ_i| ≤ g_i (FISTA with restarts);
    its KKT conditions are Coulomb's: the slip increment Δδ e_x − C (τ − τ_o) is zero
    where |τ| < g and along τ where |τ| = g."""
    b = np.zeros_like(tau_o)
    b[0] = ddelta
    x = x0.copy()
    y = x.copy()
    t = 1.0
    for k in range(maxit):
        xn = _proj(y - (apply(y - tau_o) - b) / L, g)
        if np.abs(xn - x).max() < tol:
            return xn, k
        tn = 0.5 * (1 + np.sqrt(1 + 4 * t * t))
        if ((y - xn) * (xn - x)).sum() > 0:  # restart
            tn, yn = 1.0, xn
        else:
            yn = xn + ((t - 1) / tn) * (xn - x)
        x, y, t = xn, yn, tn
    raise RuntimeError(f"FISTA did not converge in {maxit} iterations")


def _shear_step(op, L, tau, g, Q, guess, area, tol, ftol):
    """(Δδ, τ, FISTA iterations) of the step from the tractions ``tau`` to the load Q: the
    root of Σ τ_x(Δδ) area − Q (monotone in Δδ) by the secant of :func:`_secant`, each
    τ(Δδ) by :func:`_min_step` started from the last one."""
    last, count = [tau], [0]

    def residual(dd):
        t, k = _min_step(op, L, tau, g, dd, last[0], tol)
        last[0] = t
        count[0] += k
        return t[0].sum() * area - Q, t

    dd, t = _secant(residual, guess, 0.5 * abs(guess) if guess else 1e-3, ftol)
    return dd, t, count[0]


def bem_cycle(nu, x, n=24, mode="exact", steps=16, mu=1.0, a=1.0, G=1.0, rtol=1e-10):
    """The half-space under the Hertz pressure (p0 = 1, a = 1) sheared to Q* = x μP and
    cycled Q* → −Q* → Q* in ``steps`` per quarter: W, the Q–δ loop's area and the stick
    zone at Q*. ``mode`` "exact": Coulomb in 2D (slip along the traction); "mindlin":
    traction and slip along x alone (Mindlin's assumption)."""
    grid = Grid(n, a)
    X, Y, d, p = grid.X, grid.Y, grid.d, grid.p
    m = 2 if mode == "exact" else 1
    op = Operator(grid, nu, G, m)
    g = mu * p
    Pg = p.sum() * d * d
    L = 1.02 * op.largest_eigenvalue()
    tol = rtol * g.max()
    Qs = x * mu * Pg
    path = [Qs * k / steps for k in range(1, steps + 1)]
    path += [Qs - Qs * k / steps for k in range(1, 2 * steps + 1)]
    path += [-Qs + Qs * k / steps for k in range(1, 2 * steps + 1)]
    tau = np.zeros((m, len(p)))
    w = np.zeros((m, len(p)))
    stiffness = 8.0 * G * a / (2.0 - nu)  # Mindlin's Q per δ in full stick: a first guess
    W = loop = 0.0
    Qold = 0.0
    out = {}
    iters = 0
    for kstep, Q in enumerate(path):
        dd, tn, k = _shear_step(op, L, tau, g, Q, (Q - Qold) / stiffness, d * d, tol, 1e-10 * Pg)
        iters += k
        dw = -op(tn - tau)
        dw[0] += dd
        if kstep >= steps:
            W += float((tn * dw).sum() * d * d)
            loop += 0.5 * (Q + Qold) * dd
        tau, w, Qold = tn, w + dw, Q
        if kstep == steps - 1:
            stick = np.linalg.norm(tau, axis=0) < g * (1 - 1e-6)
            out["stick_x"] = np.abs(X[stick]).max() / a
            out["stick_y"] = np.abs(Y[stick]).max() / a
            if m == 2:
                sl = ~stick
                dev = np.arctan2(w[1, sl], w[0, sl])
                th = np.arctan2(Y[sl], X[sl])
                s2 = np.sin(2 * th)
                out["dev_mean_deg"] = float(np.degrees(np.abs(dev).mean()))
                out["dev_sin2_deg"] = float(np.degrees(s2 @ dev / (s2 @ s2)))
                tdev = np.arctan2(tau[1, sl], tau[0, sl])
                out["trac_dev_mean_deg"] = float(np.degrees(np.abs(tdev).mean()))
    W_MD = mindlin_3d.mindlin_deresiewicz(x, mu, Pg, G, nu, a)
    out.update(W=W, loop=loop, W_MD=W_MD, W_error=W / W_MD - 1.0, N=len(p), iters=iters,
               c_theory=(1 - x) ** (1 / 3))  # fmt: skip
    return out


# --- the coupled half-space model: the rigid flat's normal–tangential coupling ---


def _atan_term(s, t):
    return 0.5 * t * np.log(s * s + t * t) + s * np.arctan(t / s)


def coupling(xc, yc, d, nu, G):
    """M (x and y parts): tangential surface displacement at centres per unit uniform
    pressure over a cell, −(1−2ν)/(4πG) ∫ (x_f − ξ)/r²; also the normal–normal N."""
    X = xc[None, :] - xc[:, None]  # source − field = s
    Y = yc[None, :] - yc[:, None]
    x1, x2, y1, y2 = X - d / 2, X + d / 2, Y - d / 2, Y + d / 2
    # ∫∫ s/(s²+t²) ds dt ; the integrand (x_f − ξ)/r² = −s/r²
    Js = _corner(_atan_term, x1, x2, y1, y2)
    Jt = _corner(lambda a, b: _atan_term(b, a), x1, x2, y1, y2)
    k = (1 - 2 * nu) / (4 * np.pi * G)
    Mx, My = k * Js, k * Jt  # −k ∫ −s/r² = +k ∫ s/r²
    I1 = _corner(lambda a, b: a * _log_plus(b, a) + b * _log_plus(a, b), x1, x2, y1, y2)
    N = (1 - nu) / (2 * np.pi * G) * I1
    return Mx, My, N


def _fista(apply, grad_const, x0, L, lower_proj, tol, maxit=50000):
    """argmin ½ vᵀ (apply) v − grad_constᵀ v over the set ``lower_proj`` projects on."""
    x = x0.copy()
    y = x.copy()
    t = 1.0
    for k in range(maxit):
        grad = apply(y) - grad_const
        xn = lower_proj(y - grad / L)
        if np.abs(xn - x).max() < tol:
            return xn, k
        tn = 0.5 * (1 + np.sqrt(1 + 4 * t * t))
        if ((y - xn) * (xn - x)).sum() > 0:
            tn, yn = 1.0, xn
        else:
            yn = xn + ((t - 1) / tn) * (xn - x)
        x, y, t = xn, yn, tn
    return x, k


def _secant(residual, d0, step, ftol):
    """Root of the monotone increasing residual(δ) (returns δ, payload)."""
    f0, s0 = residual(d0)
    if abs(f0) < ftol:
        return d0, s0
    d1 = d0 - np.sign(f0) * abs(step)
    f1, s1 = residual(d1)
    while f0 * f1 > 0:
        step *= 2
        d0, f0, s0 = d1, f1, s1
        d1 = d1 - np.sign(f1) * abs(step)
        f1, s1 = residual(d1)
    lo, flo, hi, fhi, side = d0, f0, d1, f1, 0
    dm, sm = d1, s1
    for _ in range(200):
        dm = hi - fhi * (hi - lo) / (fhi - flo)
        fm, sm = residual(dm)
        if abs(fm) < ftol:
            break
        if fm * fhi < 0:
            lo, flo = hi, fhi
            hi, fhi, side = dm, fm, 0
        else:
            hi, fhi = dm, fm
            if side == 1:
                flo *= 0.5
            side = 1
    else:
        raise RuntimeError("the secant did not converge")
    return dm, sm


def bem_coupled_cycle(
    nu,
    x,
    n=28,
    mu=0.3,
    coupled=True,
    steps=8,
    box=1.2,
    rtol=1e-8,
    ramp=(1e-3, 4e-3, 0.016, 0.05, 0.12, 0.25, 0.45, 0.7, 1.0),
    frictional_press=True,
    stagger_tol=1e-7,
):
    """The press (by the ramp, friction on or off) and the cycle Q* → −Q* → Q*, Q* = x μP,
    of an elastic sphere (half-space, a = 1 at P) on a rigid flat; with ``coupled`` the
    normal–tangential coupling through (1 − 2ν)."""
    G, a, R = 1.0, 1.0, 1.0
    Estar = 2 * G / (1 - nu)
    P = 4 * Estar * a**3 / (3 * R)
    n_box = n
    d = 2 * box * a / n_box
    c = -box * a + d * (np.arange(n_box) + 0.5)
    X, Y = (v.ravel() for v in np.meshgrid(c, c, indexing="ij"))
    keep = X**2 + Y**2 < (box * a) ** 2
    X, Y = X[keep], Y[keep]
    Ncell = len(X)
    Cxx, Cxy, Cyy = influence(X, Y, d, nu, G)
    C = np.block([[Cxx, Cxy], [Cxy, Cyy]])
    Mx, My, Nn = coupling(X, Y, d, nu, G)
    if not coupled:
        Mx, My = 0 * Mx, 0 * My
    LC = np.linalg.eigvalsh(C)[-1]
    LN = np.linalg.eigvalsh(Nn)[-1]
    h = (X**2 + Y**2) / (2 * R)
    A = d * d
    p0 = 1.5 * P / (np.pi * a * a)
    tol_p, tol_t = rtol * p0, rtol * p0 * mu

    def normal(tau, Pt, p_start, dn_guess):
        ext = h + Mx @ tau[0] + My @ tau[1]

        def res(dn):
            p, _ = _fista(lambda v: Nn @ v, dn - ext, p_start, LN, lambda v: np.maximum(v, 0),
                          tol_p)  # fmt: skip
            return p.sum() * A - Pt, p

        return _secant(res, dn_guess, 0.05 * a * a / R + 1e-6, 10 * rtol * P)  # FISTA's noise

    def tangential(tau_o, p, p_o, Qt, dd_guess, t_start, muf):
        g = muf * p
        dM = np.vstack([Mx @ (p - p_o), My @ (p - p_o)])

        def res(dd):
            b = dM.copy()
            b[0] += dd
            t, _ = _fista(
                lambda v: (C @ (v - tau_o).ravel()).reshape(2, -1),
                b,
                t_start,
                LC,
                lambda v: _proj(v, g),
                tol_t,
            )
            return t[0].sum() * A - Qt, t

        comp = (2 - nu) / (8 * G * a)
        return _secant(res, dd_guess, max(abs(dd_guess), 1e-3 * comp * mu * P),
                       10 * rtol * mu * P)  # fmt: skip

    path = [(f * P, 0.0, frictional_press) for f in ramp]
    Qs = x * mu * P
    path += [(P, Qs * k / steps, True) for k in range(1, steps + 1)]
    path += [(P, Qs - Qs * k / steps, True) for k in range(1, 2 * steps + 1)]
    path += [(P, -Qs + Qs * k / steps, True) for k in range(1, 2 * steps + 1)]
    tau, p = np.zeros((2, Ncell)), np.zeros(Ncell)
    dn = delta = Qold = 0.0
    W = loop = 0.0
    out = {"N": Ncell}
    start = len(ramp) + steps
    for k, (Pt, Qt, fric) in enumerate(path):
        p_o, tau_o = p.copy(), tau.copy()
        muf = mu if fric else 0.0
        tn, pn, dd = tau_o.copy(), p_o.copy(), 0.0
        for _ in range(100):  # the stagger of the normal and tangential problems
            dn, pnew = normal(tn, Pt, pn, dn)
            dd, tnew = tangential(tau_o, pnew, p_o, Qt, dd, tn, muf)
            change = max(np.abs(pnew - pn).max() / p0, np.abs(tnew - tn).max() / p0)
            pn, tn = pnew, tnew
            if change < stagger_tol or not coupled:
                break
        dM = np.vstack([Mx @ (pn - p_o), My @ (pn - p_o)])
        dw = dM - (C @ (tn - tau_o).ravel()).reshape(2, -1)
        dw[0] += dd
        if k >= start:
            W += float((tn * dw).sum() * A)
            loop += 0.5 * (Qt + Qold) * dd
        p, tau, delta, Qold = pn, tn, delta + dd, Qt
        if k == len(ramp) - 1:
            out["a_press"] = float(np.sqrt((p > 0).sum() * A / np.pi))
            on = p > 0
            out["press_ratio_max"] = float((np.linalg.norm(tau, axis=0)[on] / (mu * p[on])).max())
            stuck = (np.linalg.norm(tau, axis=0) < mu * p * (1 - 1e-6)) & on
            out["press_stick"] = float(np.sqrt(stuck.sum() * A / np.pi))
            r = np.hypot(X, Y)
            q_r = (tau[0] * X + tau[1] * Y) / np.maximum(r, 1e-30)
            for name, lo, hi in (("press_qr_mid", 0.5, 0.7), ("press_qr_edge", 0.85, 0.95)):
                ring = on & (r >= lo * out["a_press"]) & (r < hi * out["a_press"])
                out[name] = float(np.mean(q_r[ring] / (mu * p[ring])))
        if k == start - 1:
            on = p > 0
            stick = on & (np.linalg.norm(tau, axis=0) < mu * p * (1 - 1e-6))
            out["stick_x"] = float(np.abs(X[stick]).max())
            out["stick_y"] = float(np.abs(Y[stick]).max())
            out["a_star"] = float(np.sqrt(on.sum() * A / np.pi))
            sl = on & ~stick
            tdev = np.arctan2(tau[1, sl], tau[0, sl])
            out["trac_dev_mean_deg"] = float(np.degrees(np.abs(tdev).mean()))
    W_MD = mindlin_3d.mindlin_deresiewicz(x, mu, P, G, nu, a)
    out.update(W=W, loop=abs(loop), W_MD=W_MD, W_error=W / W_MD - 1.0)
    return out


def bem_case(nu, x, n=24, steps=16):
    """Both BEM models at (ν, x) on an n × n grid: a row of COLUMNS (a_over_h: n / 2,
    the cells per contact radius; W_error: the exact model's against W_MD;
    W_error_mindlin: the x-only model's (the grid's own error); approximation: exact over
    x-only − 1, the error of Mindlin's assumption)."""
    t0 = time.perf_counter()
    m = bem_cycle(nu, x, n, "mindlin", steps)
    e = bem_cycle(nu, x, n, "exact", steps)
    return {
        "kind": "bem", "nu": nu, "mu": "", "a_over_h": n / 2, "height": "half-space",
        "x": x, "W": e["W"], "W_MD": e["W_MD"], "W_error": e["W_error"],
        "W_error_mindlin": m["W_error"], "approximation": e["W"] / m["W"] - 1.0,
        "stick_x": e["stick_x"] * A, "stick_y": e["stick_y"] * A,
        "c_theory": A * e["c_theory"], "slip_dev_mean_deg": e["dev_mean_deg"],
        "slip_dev_sin2_deg": e["dev_sin2_deg"], "trac_dev_mean_deg": e["trac_dev_mean_deg"],
        "seconds": time.perf_counter() - t0,
    }  # fmt: skip


def coupled_case(nu, mu, x, coupled=True, frictional_press=True, n=28):
    """The coupled BEM at (ν, μ, x): a row of COLUMNS (kind bem-coupled or bem-uncoupled;
    a_over_h: the cells per contact radius)."""
    t0 = time.perf_counter()
    r = bem_coupled_cycle(nu, x, n, mu, coupled, frictional_press=frictional_press)
    kind = ("bem-coupled" if coupled else "bem-uncoupled") + (
        "" if frictional_press else ", frictionless press"
    )
    return {
        "kind": kind, "nu": nu, "mu": mu, "a_over_h": round(n / 2.4, 2),
        "height": "half-space", "x": x, "W": r["W"], "W_MD": r["W_MD"],
        "W_error": r["W_error"], "a_fe": r["a_star"] * A, "a_fit": r["a_press"] * A,
        "stick_x": r["stick_x"] * A, "stick_y": r["stick_y"] * A,
        "c_theory": A * (1 - x) ** (1 / 3), "trac_dev_mean_deg": r["trac_dev_mean_deg"],
        "press_qr_mid": r["press_qr_mid"], "press_qr_edge": r["press_qr_edge"],
        "loop_area_ratio": r["loop"] / r["W"], "seconds": time.perf_counter() - t0,
    }  # fmt: skip


def commit():
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                             capture_output=True, text=True)  # fmt: skip
        return out.stdout.strip()
    except OSError:
        return ""


def append_csv(row):
    """Add ``row`` to results/bench/mindlin_energy.csv (rewritten in COLUMNS' order)."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    rows = []
    if CSV.exists():
        with open(CSV, newline="") as f:
            rows = list(csv.DictReader(f))
    rows.append(row)
    with open(CSV, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def _stamp(row):
    import os

    row["commit"] = commit()
    row["load"] = f"{os.getloadavg()[0]:.1f}"
    return row


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("kind", choices=("fe", "bem", "coupled", "one", "press"))
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--case", type=float, nargs="+", metavar="V",
                        help="with 'one': a single FE case, NU MU A_H X [H [R "
                        "[PRESS_FRICTION]]]; with 'press': the press alone, NU MU A_H [R]; "
                        "with 'coupled': one row, NU MU X [COUPLED [FRICTIONAL_PRESS]] "
                        "(flags 1 or 0)")  # fmt: skip
    parser.add_argument("--n", type=int, default=28, help="with 'coupled': cells across the box")
    parser.add_argument("--element", default="tet1", choices=("tet1", "hex2"),
                        help="with 'one': the sphere's elements")  # fmt: skip
    parser.add_argument("--size-far", type=float, default=None,
                        help="with 'one': mesh.size_far (default R/4)")  # fmt: skip
    parser.add_argument("--fine-radius", type=float, default=None,
                        help="with 'one': mesh.fine_radius (default 1.5 a)")  # fmt: skip
    args = parser.parse_args()
    if args.kind == "press":
        row = _stamp(press_case(*args.case))
        table([row], ["kind", "nu", "mu", "a_over_h", "a_over_R", "press_qr_mid",
                      "press_qr_edge", "commit", "load"])  # fmt: skip
    elif args.kind == "one":
        mesh = {"element": args.element, "size_far": args.size_far, "fine_radius": args.fine_radius}
        row = _stamp(fe_case(*args.case, **mesh))
        append_csv(row)
        table([row], COLUMNS)
    elif args.kind == "bem":
        for case in [c for c in BEM_CASES if c[2] == 24] if args.quick else BEM_CASES:
            row = _stamp(bem_case(*case))
            append_csv(row)
            table([row], COLUMNS)
    elif args.kind == "coupled":
        cases = COUPLED_CASES[:3] if args.quick else COUPLED_CASES
        if args.case:  # NU MU X [COUPLED [FRICTIONAL_PRESS]], the flags 1 or 0
            nu, mu, x, *flags = args.case
            cases = [(nu, mu, x, *(bool(f) for f in flags))]
        for case in cases:
            row = _stamp(coupled_case(*case, n=args.n))
            append_csv(row)
            table([row], COLUMNS)
    else:
        for case in [c for c in FE_CASES if c[2] == 5] if args.quick else FE_CASES:
            row = _stamp(fe_case(*case))
            append_csv(row)
            table([row], COLUMNS)
