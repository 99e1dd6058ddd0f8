"""Linear potential-flow sloshing modes of a horizontal circular-cylinder tank with flat ends.

An independent reference for the liquid's linear response, against which the tests compare
the FMU's force. numpy only.

Problem
-------
Tank: horizontal circular cylinder of radius R and cylindrical length L, flat ends at
x = +-L/2, rigid; liquid inviscid and incompressible, filled to the height h = 2 R * fill
from the bottom. Cross-section coordinates (y, z) with the origin on the tank axis; the free
surface at rest is the chord z = zs = h - R, |y| <= b = sqrt(R^2 - zs^2); the liquid's
cross-section is the circular segment below it, of area A, and the liquid mass is
m = rho L A. Gravity g = 9.81 m/s^2 along -z.

Linear sloshing modes (velocity potential Phi_n e^{i omega_n t}):

    laplace(Phi) = 0 in the liquid,   dPhi/dn = 0 on the wetted wall,
    dPhi/dz = lambda Phi on the free surface,   lambda = omega^2 / g.

* Lateral (y) modes are the 2D modes of the segment (the ends are far: L does not enter).
* Longitudinal (x) modes with flat ends separate as Phi = sin(k x) psi(y, z), where
  dPhi/dx = 0 at x = +-L/2 gives k = (2j - 1) pi / L for the x-odd modes that an x
  translation excites, and psi solves in the segment

      -laplace(psi) + k^2 psi = 0,   dpsi/dn = 0 on the wall,   dpsi/dz = lambda psi on the
      free surface.

  (The x-even family k = 2 j pi / L has no projection on x and is not excited.)
* Vertical translation excites no mode linearly: the response is that of a rigid mass.

Modal masses (derivation)
-------------------------
Let the tank translate with velocity U(t) along a horizontal unit vector e (coordinate
X = y or x) and acceleration a = dU/dt. The absolute potential is Phi = U X + sum_n R_n(t)
phi_n, where phi_n are the modes above (dphi_n/dn = 0 on the wall, phi_n,z = lambda_n phi_n
on the free surface F), orthogonal on F: int_F phi_n phi_m dS = N_n delta_nm. Expand the
trace of X on F as X = sum_n c_n phi_n, c_n = int_F X phi_n dS / N_n (the constant mode,
lambda = 0, has c = 0 by symmetry). With the elevation eta = sum eta_n phi_n the linear
free-surface conditions are

    kinematic   d eta_n / dt = lambda_n R_n,
    dynamic     a c_n + dR_n/dt + g eta_n = 0,
    hence       d^2 eta_n / dt^2 + omega_n^2 eta_n = -lambda_n c_n a(t),  omega_n^2 = g lambda_n.

The horizontal force that the tank exerts on the liquid is the rate of the liquid's momentum,
F = rho d/dt int_V dPhi/dX dV = m a + rho sum_n (dR_n/dt) int_wall phi_n n_X dS (n_X = 0 on
F). Green's second identity with the harmonic X gives int_wall phi_n n_X dS = int_F X
dphi_n/dn dS = lambda_n c_n N_n, so

    F = m a - rho sum_n lambda_n c_n^2 N_n a - rho g sum_n lambda_n c_n N_n eta_n.

For a(t) = a0 e^{i omega t}, eta_n = -lambda_n c_n a / (omega_n^2 - omega^2) and

    F / (m a) = 1 - sum_n mu_n omega^2 / (omega^2 - omega_n^2),
    mu_n = rho lambda_n c_n^2 N_n / m = rho lambda_n (int_F X phi_n dS)^2 / (m N_n),

the spring-mass (pendulum) equivalent: mode n is a mass mu_n m on a spring of natural
frequency omega_n, i.e. a pendulum of length l_n = g / omega_n^2; 1 - sum mu_n moves rigidly.
For a step of acceleration, eta_n = -lambda_n c_n a0 (1 - cos omega_n t) / omega_n^2 gives
F / (m a0) = 1 - sum_n mu_n cos(omega_n t).

Sum rules, used as checks:

* sum over all n of mu_n = (rho/m) int_F X (DtN X) dS = int |grad chi|^2 dV / V, with chi
  harmonic, chi = X on F, dchi/dn = 0 on the wall: the liquid that is not "frozen" at high
  frequency; it is < 1.
* sum_n mu_n / lambda_n = sum_n c_n^2 N_n rho / m = int_F X^2 dS / V (Parseval): the
  quasi-static term, F/(m a) = 1 + omega^2 sum_n mu_n / omega_n^2 + O(omega^4). Laterally
  int_F y^2 dy / A = 2 b^3 / (3 A) = d, the depth of the liquid's centroid below the tank
  axis: quasi-statically the liquid turns rigidly about the axis (the wall is a circle), a
  pendulum of length d hinged on the axis, and sum_n mu_n l_n = d. At half fill the first
  mode's pendulum, l_1 = g / omega_1^2 = 1.033 m for R = 1.4 m, carries mu_1 = 0.569.
  Longitudinally int_F x^2 dS / V = b L^2 / (6 A).

For the lateral modes (2D, per unit length) mu_n = lambda_n (int_F y phi_n dy)^2 /
(A int_F phi_n^2 dy). For the longitudinal modes, with int x sin(k x) dx = 2 (-1)^{j+1} / k^2
and int sin^2(k x) dx = L/2 over the length,

    mu_{j,n} = 8 lambda (int_F psi dy)^2 / (k^4 L^2 A int_F psi^2 dy);

only the y-even psi are excited.

Discretisation
--------------
Finite elements: isoparametric P2 triangles on a triangulation of the segment. The
problem is condensed on the free-surface degrees of freedom: with the stiffness
K = int grad N_i . grad N_j + k^2 N_i N_j (k = 0 laterally) split into interior (i) and
free-surface (s) blocks, the discrete Dirichlet-to-Neumann (Steklov) matrix is
S = K_ss - K_si K_ii^-1 K_is, and the modes solve S v = lambda M v with M the free-surface
mass matrix (P2 on the chord). That generalised symmetric problem is reduced by the Cholesky
factor of M, M = C C^T: (C^-1 S C^-T) u = lambda u, v = C^-T u, v^T M v = 1. In that
normalisation mu_n = lambda_n (v_n^T M y)^2 / A exactly as above, the discrete sum of all
lateral mu_n is y^T S y / A, and sum_n mu_n / lambda_n = y^T M y / A holds to rounding.

Mesh. The free surface meets the wall at the two contact points with the interior angle
beta = arccos(-zs / R) (acute below half fill, obtuse above), where the modes are least
regular. The conformal map zeta = y + i (z - zs) = b tanh(w / 2) takes the strip
w = tau + i sigma, -beta < sigma < 0, onto the segment: sigma = 0 is the free surface,
sigma = -beta the wall, tau = -+inf the contact points (bipolar coordinates). The mesh is
the image of a structured P2 grid of the strip truncated at |tau| <= T, closed by a fan of
triangles at each contact point: uniform in y along the middle of the free surface,
geometrically graded (ratio exp(dtau_max)) into the corners, and graded in sigma away from
the free surface. Being conformal, the map keeps the cells' shapes; the quadrilaterals are
split along mirrored diagonals on the two halves so that the mesh is symmetric in y and the
discrete modes are exactly even or odd. The nodes are ordered column by column in tau, so
K_ii is block tridiagonal and the condensation is a block forward elimination (numpy has no
sparse solver): S = K_ss - sum_m Bt_m^T Dt_m^-1 Bt_m with Dt_{m+1} = D_{m+1} - E_m^T Dt_m^-1
E_m and Bt_{m+1} = B_{m+1} - E_m^T Dt_m^-1 Bt_m (block LDL^T of K_ii).

Check values (classical results for the horizontal circular cylinder: Budiansky, B., 1960,
"Sloshing of liquids in circular canals and spherical tanks", J. Aerospace Sci. 27(3),
161-173; McIver, P., 1989, "Sloshing frequencies for cylindrical and spherical containers
filled to an arbitrary depth", J. Fluid Mech. 201, 243-257; Faltinsen, O. M. & Timokha,
A. N., 2009, "Sloshing", Cambridge University Press): at half fill omega_1^2 R / g =
1.3557 for the first antisymmetric mode, 3.0331 for the first symmetric one and 4.6510 for
the second antisymmetric one.

Units: SI; `fill` is h / D (0 < fill < 1), frequencies in Hz unless named omega (rad/s).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

G = 9.81
"""Gravitational acceleration [m/s^2]."""

RADIUS = 1.4
"""Default tank radius [m]."""

LENGTH = 12.0
"""Default cylindrical length of the tank [m]."""

TABLE_FILLS = (0.3, 0.5, 0.7, 0.8, 0.95)
"""Fills h/D of the reference table."""

DIRECTIONS = ("lateral", "longitudinal", "vertical")

N_FS_LATERAL = 96
"""Default mesh size of the lateral problem: number of P2 elements across the middle of the
free surface (the 8th antisymmetric mode then has ~6 elements per wavelength)."""

N_FS_LONGITUDINAL = 32
"""Default mesh size of the longitudinal problem, solved once per harmonic; the excited
cross-section modes are smooth in y, converged to ~1e-5 on this mesh."""

TOL = 1e-4
"""Default truncation: the mass fraction of the modes left out is at most this."""


# --------------------------------------------------------------------------------------------
# Geometry


@dataclass(frozen=True)
class Segment:
    """The liquid's cross-section, a circular segment below the chord z = zs.

    alpha = arccos(-zs / R) is the half-angle of the wetted arc seen from the axis and also
    the interior angle between free surface and wall at the contact points;
    area = R^2 (alpha - sin(alpha) cos(alpha)); the centroid lies at the depth
    d = 2 b^3 / (3 A) below the axis.
    """

    radius: float
    fill: float
    zs: float
    half_width: float
    alpha: float
    area: float

    @property
    def depth(self) -> float:
        """Liquid depth h = 2 R fill [m]."""
        return 2.0 * self.radius * self.fill

    @property
    def centroid_depth(self) -> float:
        """Depth of the liquid's centroid below the tank axis, 2 b^3 / (3 A) [m]."""
        return 2.0 * self.half_width**3 / (3.0 * self.area)


def segment(fill: float, radius: float = RADIUS) -> Segment:
    """Geometry of the liquid cross-section at the fill h/D = `fill`."""
    fill = float(fill)
    radius = float(radius)
    if not (0.0 < fill < 1.0):
        raise ValueError(f"fill h/D must lie strictly between 0 and 1, got {fill}")
    if not radius > 0.0:
        raise ValueError(f"radius must be positive, got {radius}")
    zs = (2.0 * fill - 1.0) * radius
    alpha = math.acos(-zs / radius)
    b = radius * math.sin(alpha)
    area = radius**2 * (alpha - math.sin(alpha) * math.cos(alpha))
    return Segment(radius, fill, zs, b, alpha, area)


# --------------------------------------------------------------------------------------------
# Mesh


@dataclass(frozen=True)
class Mesh:
    """A P2 triangulation, its free-surface nodes and the block structure of the interior.

    nodes: (N, 2) positions (y, z); tris: (ne, 6) node ids (three vertices counter-clockwise,
    then the mid-side nodes of edges 01, 12, 20); fs: free-surface node ids in increasing y
    (consecutive triples are the P2 edges); block, local: for every interior node its block
    (a group of node columns) and its index within the block, -1 for free-surface nodes.
    Interior nodes couple only within a block or with the next one.
    """

    nodes: np.ndarray
    tris: np.ndarray
    fs: np.ndarray
    block: np.ndarray
    local: np.ndarray
    n_blocks: int
    block_size: int


def _grid_mesh(grid: np.ndarray, fans: tuple | None) -> Mesh:
    """Mesh of a structured P2 grid of node positions grid[c, r] (c along the free surface,
    r upwards, the last row being the free surface), optionally closed on the left and right
    by a fan of triangles to a corner point.

    `fans` = (left_corner, left_mids, right_corner, right_mids): the corner positions and the
    positions of the mid-side nodes between the corner and the first/last column's vertex
    nodes (rows 0, 2, 4, ...).
    """
    nc, nr = grid.shape[:2]
    n_t, n_s = (nc - 1) // 2, (nr - 1) // 2
    top = nr - 1

    def gid(c, r):
        return c * nr + r

    nodes = [grid.reshape(-1, 2)]
    n = nc * nr
    tris = []
    ci, ri = np.meshgrid(np.arange(n_t), np.arange(n_s), indexing="ij")
    ci, ri = ci.ravel(), ri.ravel()
    c0, c1, cm = 2 * ci, 2 * ci + 2, 2 * ci + 1
    r0, r1, rm = 2 * ri, 2 * ri + 2, 2 * ri + 1
    left = ci < n_t // 2
    # Left half: diagonal (c0,r0)-(c1,r1); right half: the mirror, diagonal (c1,r0)-(c0,r1).
    a, b_, c_, d = gid(c0, r0), gid(c1, r0), gid(c1, r1), gid(c0, r1)
    ab, bc, cd, da, ctr = gid(cm, r0), gid(c1, rm), gid(cm, r1), gid(c0, rm), gid(cm, rm)
    t1 = np.where(left[:, None], np.stack([a, b_, c_, ab, bc, ctr], 1),
                  np.stack([a, b_, d, ab, ctr, da], 1))
    t2 = np.where(left[:, None], np.stack([a, c_, d, ctr, cd, da], 1),
                  np.stack([b_, c_, d, bc, cd, ctr], 1))
    tris += [t1, t2]

    block = np.empty(n, dtype=np.int64)
    cols = np.repeat(np.arange(nc), nr)
    rows = np.tile(np.arange(nr), nc)
    block[:] = (cols + 1) // 2
    fs_ids = [gid(np.arange(nc), top)]
    n_blocks = n_t + 1
    if fans is not None:
        lc, lm, rc, rm_ = fans
        n_v = n_s + 1
        il = n + np.arange(n_v)  # left fan mids, rows 0, 2, ..., top
        icl = n + n_v
        ir = n + n_v + 1 + np.arange(n_v)
        icr = n + 2 * n_v + 1
        nodes += [np.asarray(lm), np.asarray(lc)[None], np.asarray(rm_), np.asarray(rc)[None]]
        j = np.arange(n_s)
        tris.append(np.stack([np.full(n_s, icl), gid(0, 2 * j), gid(0, 2 * j + 2),
                              il[j], gid(0, 2 * j + 1), il[j + 1]], 1))
        tris.append(np.stack([np.full(n_s, icr), gid(nc - 1, 2 * j + 2), gid(nc - 1, 2 * j),
                              ir[j + 1], gid(nc - 1, 2 * j + 1), ir[j]], 1))
        block = np.concatenate([block, np.zeros(n_v + 1, np.int64),
                                np.full(n_v + 1, n_t + 1, np.int64)])
        rows = np.concatenate([rows, 2 * np.arange(n_v), [top], 2 * np.arange(n_v), [top]])
        fs_ids = [[icl, il[-1]]] + fs_ids + [[ir[-1], icr]]
        n_blocks = n_t + 2
    nodes = np.concatenate(nodes)
    tris = np.concatenate(tris).astype(np.int64)
    fs = np.concatenate([np.asarray(f, dtype=np.int64) for f in fs_ids])
    on_fs = np.zeros(len(nodes), bool)
    on_fs[fs] = True
    on_fs[rows == top] = True
    assert np.count_nonzero(on_fs) == len(fs)
    block = np.where(on_fs, -1, block)
    local = np.full(len(nodes), -1, np.int64)
    size = 0
    for m in range(n_blocks):
        ids = np.flatnonzero(block == m)
        local[ids] = np.arange(len(ids))
        size = max(size, len(ids))
    return Mesh(nodes, tris, fs, block, local, n_blocks, size)


def _graded(first: float, ratio: float, largest: float, total: float) -> np.ndarray:
    """Cell sizes growing geometrically from `first` by `ratio` up to `largest`, rescaled to
    add up to `total` (at least two cells)."""
    sizes = []
    s = first
    while sum(sizes) < total:
        sizes.append(s)
        s = min(s * ratio, largest)
    sizes = np.array(sizes if len(sizes) >= 2 else [total / 2, total / 2])
    return sizes * (total / sizes.sum())


def _p2_line(v: np.ndarray) -> np.ndarray:
    """P2 node coordinates (vertices and midpoints) of the vertex coordinates v."""
    out = np.empty(2 * len(v) - 1)
    out[0::2] = v
    out[1::2] = 0.5 * (v[1:] + v[:-1])
    return out


def segment_mesh(fill: float, radius: float = RADIUS, n_fs: int = N_FS_LATERAL,
                 t_max: float = 12.0, dtau_max: float = 0.5) -> tuple[Mesh, Segment]:
    """P2 mesh of the liquid cross-section (see the module's docstring).

    n_fs: number of elements across the middle of the free surface (uniform spacing
    2b/n_fs in y there, i.e. dtau = 4/n_fs at tau = 0); t_max: truncation |tau| <= T of the
    strip, the fans covering the rest (corner tips of size ~ 2 b e^-T); dtau_max: the
    largest step in tau, i.e. the grading ratio exp(dtau_max) into the corners. The wall's
    cells are also kept shorter than R/4.
    """
    seg = segment(fill, radius)
    b, beta = seg.half_width, seg.alpha
    # Node density in tau: uniform in y (dy/dtau = (b/2) sech^2(tau/2)) capped by dtau_max,
    # and wall cells no longer than R/4 (|dzeta/dw| = (b/2) |sech^2(w/2)| on sigma = -beta,
    # large at the bottom of a nearly full tank).
    t = np.linspace(0.0, t_max, 4001)
    wall_scale = 0.5 * b * np.abs(1.0 / np.cosh(0.5 * (t - 1j * beta)) ** 2)
    rho = np.maximum.reduce([np.full_like(t, 1.0 / dtau_max),
                             0.25 * n_fs / np.cosh(0.5 * t) ** 2, wall_scale / (0.25 * radius)])
    s = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(t))])
    n_half = max(2, int(round(s[-1])))
    tau_half = np.interp(np.linspace(0.0, s[-1], n_half + 1), s, t)
    tau = np.concatenate([-tau_half[::-1], tau_half[1:]])
    dtau0 = 4.0 / n_fs
    dsig = _graded(0.5 * dtau0, 1.25, 0.2, beta)
    sigma = -np.concatenate([[0.0], np.cumsum(dsig)])[::-1]  # -beta ... 0
    sigma[-1] = 0.0
    tp, sp = _p2_line(tau), _p2_line(sigma)
    w = tp[:, None] + 1j * sp[None, :]
    zeta = b * np.tanh(0.5 * w)
    grid = np.stack([zeta.real, zeta.imag + seg.zs], axis=-1)
    grid[:, -1, 1] = seg.zs  # the free surface, exactly
    # Wall nodes exactly on the circle.
    wall = grid[:, 0, :]
    grid[:, 0, :] = wall * (radius / np.linalg.norm(wall, axis=1))[:, None]

    def fan(corner, column):
        mids = 0.5 * (corner[None, :] + column[0::2])
        mids[0] *= radius / np.linalg.norm(mids[0])
        mids[-1, 1] = seg.zs
        return mids

    lc, rc = np.array([-b, seg.zs]), np.array([b, seg.zs])
    fans = (lc, fan(lc, grid[0]), rc, fan(rc, grid[-1]))
    return _grid_mesh(grid, fans), seg


def rectangle_mesh(half_width: float, depth: float, n_y: int = 32, n_z: int = 16) -> Mesh:
    """P2 mesh of the rectangle |y| <= half_width, -depth <= z <= 0 (free surface z = 0),
    uniform in y, graded in z towards the free surface: a closed-form test of the solver."""
    yv = np.linspace(-half_width, half_width, 2 * (n_y // 2) + 1)
    dz = _graded(depth / (2.0 * n_z), 1.15, 4.0 * depth / n_z, depth)
    zv = -np.concatenate([[0.0], np.cumsum(dz)])[::-1]
    zv[-1] = 0.0
    yp, zp = _p2_line(yv), _p2_line(zv)
    grid = np.stack(np.broadcast_arrays(yp[:, None], zp[None, :]), axis=-1).astype(float)
    return _grid_mesh(grid, None)


# --------------------------------------------------------------------------------------------
# Finite elements


def _triangle_quadrature(n: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Collapsed (Duffy) Gauss rule on the reference triangle, exact to degree 2n - 2."""
    x, w = np.polynomial.legendre.leggauss(n)
    u, wu = 0.5 * (x + 1.0), 0.5 * w
    uu, vv = np.meshgrid(u, u, indexing="ij")
    ww = np.outer(wu, wu) * (1.0 - uu)
    return np.stack([uu.ravel(), (vv * (1.0 - uu)).ravel()], 1), ww.ravel()


def _p2_shape(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """P2 shape functions N (nq, 6) and their reference gradients dN (nq, 6, 2) at q."""
    xi, eta = q[:, 0], q[:, 1]
    l0, l1, l2 = 1.0 - xi - eta, xi, eta
    n = np.stack([l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1),
                  4 * l0 * l1, 4 * l1 * l2, 4 * l2 * l0], 1)
    # d(l0, l1, l2)/d(xi, eta) = (-1,-1), (1,0), (0,1)
    d0 = np.array([-1.0, -1.0])
    d1 = np.array([1.0, 0.0])
    d2 = np.array([0.0, 1.0])
    dn = np.stack([
        (4 * l0 - 1)[:, None] * d0, (4 * l1 - 1)[:, None] * d1, (4 * l2 - 1)[:, None] * d2,
        4 * (l1[:, None] * d0 + l0[:, None] * d1), 4 * (l2[:, None] * d1 + l1[:, None] * d2),
        4 * (l0[:, None] * d2 + l2[:, None] * d0)], 1)
    return n, dn


def element_matrices(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Isoparametric P2 stiffness int grad N_a . grad N_b and mass int N_a N_b, (ne, 6, 6),
    of the elements with node positions xy (ne, 6, 2)."""
    q, w = _triangle_quadrature()
    n, dn = _p2_shape(q)
    jac = np.einsum("eai,qak->eqik", xy, dn)  # d(y,z)/d(xi,eta)
    det = jac[..., 0, 0] * jac[..., 1, 1] - jac[..., 0, 1] * jac[..., 1, 0]
    if not np.all(det > 0.0):
        raise ValueError("mesh has inverted or degenerate elements")
    inv = np.empty_like(jac)
    inv[..., 0, 0], inv[..., 1, 1] = jac[..., 1, 1] / det, jac[..., 0, 0] / det
    inv[..., 0, 1], inv[..., 1, 0] = -jac[..., 0, 1] / det, -jac[..., 1, 0] / det
    grad = np.einsum("eqki,qak->eqai", inv, dn)  # J^-T dN
    wd = det * w[None, :]
    k = np.einsum("eq,eqai,eqbi->eab", wd, grad, grad)
    m = np.einsum("eq,qa,qb->eab", wd, n, n)
    return k, m


def free_surface_mass(y: np.ndarray) -> np.ndarray:
    """P2 mass matrix int N_a N_b dy on the chord through the nodes y (increasing; the
    triples y[2i], y[2i+1], y[2i+2] are the edges, isoparametric)."""
    x, w = np.polynomial.legendre.leggauss(4)
    nq = np.stack([0.5 * x * (x - 1), 1 - x**2, 0.5 * x * (x + 1)], 1)
    dnq = np.stack([x - 0.5, -2 * x, x + 0.5], 1)
    ne = (len(y) - 1) // 2
    ye = np.stack([y[0:-1:2], y[1::2], y[2::2]], 1)
    dyds = ye @ dnq.T  # (ne, nq)
    if not np.all(dyds > 0.0):
        raise ValueError("free-surface nodes not increasing")
    me = np.einsum("eq,qa,qb->eab", dyds * w, nq, nq)
    m = np.zeros((len(y), len(y)))
    for a in range(3):
        for b in range(3):
            np.add.at(m, (2 * np.arange(ne) + a, 2 * np.arange(ne) + b), me[:, a, b])
    return m


@dataclass(frozen=True)
class _Blocks:
    """K split as free-surface block Kss, coupling B[m] = K_(block m),s and the block
    tridiagonal interior: diagonal blocks D[m], upper blocks E[m] = K_(m),(m+1)."""

    kss: np.ndarray
    b: np.ndarray
    d: np.ndarray
    e: np.ndarray


def _split(mesh: Mesh, ke: np.ndarray, pad: float) -> _Blocks:
    """Scatter the element matrices ke into the block structure of `mesh`."""
    nfs, nb, nblk = len(mesh.fs), mesh.block_size, mesh.n_blocks
    fs_index = np.full(len(mesh.nodes), -1, np.int64)
    fs_index[mesh.fs] = np.arange(nfs)
    ii = np.broadcast_to(mesh.tris[:, :, None], ke.shape).ravel()
    jj = np.broadcast_to(mesh.tris[:, None, :], ke.shape).ravel()
    v = ke.ravel()
    fi, fj = fs_index[ii], fs_index[jj]
    bi, bj = mesh.block[ii], mesh.block[jj]
    li, lj = mesh.local[ii], mesh.local[jj]
    sel = (fi >= 0) & (fj >= 0)
    kss = np.bincount(fi[sel] * nfs + fj[sel], v[sel], nfs * nfs).reshape(nfs, nfs)
    sel = (fi < 0) & (fj >= 0)
    b = np.bincount((bi[sel] * nb + li[sel]) * nfs + fj[sel], v[sel],
                    nblk * nb * nfs).reshape(nblk, nb, nfs)
    inner = (fi < 0) & (fj < 0)
    if np.any(inner & (np.abs(bi - bj) > 1)):
        raise ValueError("interior couples blocks that are not neighbours")
    sel = inner & (bi == bj)
    d = np.bincount((bi[sel] * nb + li[sel]) * nb + lj[sel], v[sel],
                    nblk * nb * nb).reshape(nblk, nb, nb)
    sel = inner & (bj == bi + 1)
    e = np.bincount((bi[sel] * nb + li[sel]) * nb + lj[sel], v[sel],
                    nblk * nb * nb).reshape(nblk, nb, nb)
    counts = np.bincount(mesh.block[mesh.block >= 0], minlength=nblk)
    for m in range(nblk):
        idx = np.arange(counts[m], nb)
        d[m, idx, idx] = pad  # unused slots: decoupled unknowns
    return _Blocks(kss, b, d, e)


def _condense(kss, b, d, e) -> np.ndarray:
    """Schur complement S = Kss - B^T K_ii^-1 B of the block tridiagonal K_ii.

    Block LDL^T elimination from both ends towards the middle block p: eliminating block m
    into its neighbour q updates D_q -= K_qm Dt_m^-1 K_mq and Bt_q -= K_qm Dt_m^-1 Bt_m,
    and adds Bt_m^T Dt_m^-1 Bt_m to B^T K_ii^-1 B; last the middle block, which got both
    sides' updates. Bt_m is non-zero only in the columns of the free-surface nodes coupled
    to the blocks already eliminated, which the two sweeps keep to about half of them.
    The arrays may carry leading batch dimensions (several problems of one mesh):
    kss (..., nfs, nfs), b (..., n_blk, nb, nfs), d and e (..., n_blk, nb, nb).
    """
    n_blk, nb, nfs = b.shape[-3:]
    p = n_blk // 2
    nonzero = np.any(b != 0.0, axis=tuple(range(b.ndim - 3)) + (b.ndim - 2,))
    cols = [np.flatnonzero(nonzero[m]) for m in range(n_blk)]
    acc = np.zeros_like(kss)

    def t(x):
        return np.swapaxes(x, -1, -2)

    def sweep(order, couple):
        dt, bt = d[..., order[0], :, :], b[..., order[0], :, :]
        lo, hi = nfs, 0
        for m, q in zip(order[:-1], order[1:]):
            if len(cols[m]):
                lo, hi = min(lo, cols[m][0]), max(hi, cols[m][-1] + 1)
            lo_, hi_ = min(lo, hi), hi
            c = couple(m, q)  # K_m,q
            x = np.linalg.solve(dt, np.concatenate([c, bt[..., lo_:hi_]], axis=-1))
            xe, xb = x[..., :nb], x[..., nb:]
            acc[..., lo_:hi_, lo_:hi_] += t(bt[..., lo_:hi_]) @ xb
            dt = d[..., q, :, :] - t(c) @ xe
            bt = b[..., q, :, :].copy()
            bt[..., lo_:hi_] -= t(c) @ xb
        return dt, bt

    dl, bl = sweep(list(range(0, p + 1)), lambda m, q: e[..., m, :, :])
    dr, br = sweep(list(range(n_blk - 1, p - 1, -1)), lambda m, q: t(e[..., q, :, :]))
    dp, bp = dl + dr - d[..., p, :, :], bl + br - b[..., p, :, :]
    acc += t(bp) @ np.linalg.solve(dp, bp)
    s = kss - acc
    return 0.5 * (s + t(s))


def generalized_eigh(s: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs of S v = lambda M v (S symmetric, M symmetric positive definite) by the
    Cholesky reduction M = C C^T, (C^-1 S C^-T) u = lambda u, v = C^-T u; V^T M V = I,
    lambda ascending."""
    c = np.linalg.cholesky(m)
    ci = np.linalg.solve(c, np.eye(len(m)))
    a = ci @ s @ ci.T  # s may be a stack (..., n, n)
    lam, u = np.linalg.eigh(0.5 * (a + np.swapaxes(a, -1, -2)))
    return lam, ci.T @ u


class Steklov:
    """The discrete sloshing (Steklov) problem on a mesh: for a wavenumber k, the modes of
    -laplace(psi) + k^2 psi = 0, dpsi/dn = 0 on the wall, dpsi/dz = lambda psi on the free
    surface (the last row of the mesh), condensed on the free-surface nodes.

    Attributes: y (free-surface node positions), mass (the free-surface mass matrix M),
    mirror (the permutation y -> -y of the free-surface nodes, if the mesh is symmetric).
    """

    def __init__(self, mesh: Mesh):
        self.mesh = mesh
        ke, me = element_matrices(mesh.nodes[mesh.tris])
        self._k = _split(mesh, ke, 1.0)
        self._m = _split(mesh, me, 0.0)
        self.y = mesh.nodes[mesh.fs, 0]
        self.mass = free_surface_mass(self.y)
        self.mirror = np.arange(len(self.y))[::-1]

    def dtn(self, k=0.0) -> np.ndarray:
        """Discrete Dirichlet-to-Neumann matrix S(k) on the free-surface nodes; for an array
        of wavenumbers, the stack of them (k.shape + (nfs, nfs))."""
        k2 = np.asarray(k, dtype=float) ** 2
        kb, mb = self._k, self._m

        def at(a, b, rank):
            return a + k2.reshape(k2.shape + (1,) * rank) * b

        return _condense(at(kb.kss, mb.kss, 2), at(kb.b, mb.b, 3), at(kb.d, mb.d, 3),
                         at(kb.e, mb.e, 3))

    def modes(self, k=0.0):
        """(lambda, V, parity, S): eigenvalues ascending, M-orthonormal free-surface mode
        shapes (columns), parity +1 (even in y) or -1 (odd) and the DtN matrix; stacked
        along leading dimensions for an array k."""
        s = self.dtn(k)
        lam, v = generalized_eigh(s, self.mass)
        parity = np.einsum("...ia,ij,...ja->...a", v, self.mass, v[..., self.mirror, :])
        return lam, v, parity, s


# --------------------------------------------------------------------------------------------
# Modes of the tank


@dataclass(frozen=True)
class ModeSet:
    """The modes that a translation in `direction` excites, in increasing frequency.

    omega [rad/s], freq_hz, mass_fraction mu_n (modal mass / liquid mass), lam = omega^2/g
    [1/m]; for longitudinal modes j (x-harmonic, k = (2j-1) pi / L) and n (order of the
    cross-section mode within that j, 0 first); for lateral modes n is the order among the
    antisymmetric modes and j is 0. total: sum of mu over all modes of the discretisation
    (lateral: y^T S y / A; longitudinal: the discrete per-harmonic totals for the harmonics
    solved plus a bound on the rest); truncation: total - sum(mass_fraction), the mass
    fraction of the modes left out (at most `tol`); static: sum over all modes of mu_n /
    lambda_n, int_F X^2 dS / V [m] (lateral: the centroid's depth below the axis).
    """

    direction: str
    fill: float
    radius: float
    length: float
    omega: np.ndarray
    mass_fraction: np.ndarray
    j: np.ndarray
    n: np.ndarray
    total: float
    truncation: float
    static: float
    n_fs: int

    @property
    def freq_hz(self) -> np.ndarray:
        return self.omega / (2.0 * math.pi)

    @property
    def lam(self) -> np.ndarray:
        return self.omega**2 / G

    @property
    def pendulum_length(self) -> np.ndarray:
        """Equivalent pendulum lengths g / omega_n^2 [m]."""
        return G / self.omega**2


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float if np.asarray(a).dtype.kind == "f" else np.int64)
    a.flags.writeable = False
    return a


@functools.lru_cache(maxsize=64)
def _solver(fill: float, radius: float, n_fs: int) -> tuple[Steklov, Segment]:
    mesh, seg = segment_mesh(fill, radius, n_fs)
    return Steklov(mesh), seg


@functools.lru_cache(maxsize=64)
def lateral_spectrum(fill: float, radius: float = RADIUS, n_fs: int = N_FS_LATERAL):
    """All discrete lateral cross-section modes: (lam_R, parity, mu) with lam_R = omega^2 R/g
    ascending (the first is the constant mode, 0), parity +1/-1 (even/odd in y) and the mass
    fraction (0 for the even modes)."""
    st, seg = _solver(float(fill), float(radius), int(n_fs))
    lam, v, parity, _ = st.modes(0.0)
    mu = lam * (v.T @ (st.mass @ st.y)) ** 2 / seg.area
    return _frozen(lam * seg.radius), _frozen(np.round(parity)), _frozen(mu)


def _truncate(mu: np.ndarray, total: float, tol: float) -> int:
    """Number of leading modes whose mass fractions add up to within tol of total."""
    rest = total - np.cumsum(mu)
    ok = np.flatnonzero(rest <= tol)
    return int(ok[0]) + 1 if len(ok) else len(mu)


@functools.lru_cache(maxsize=64)
def lateral_modes(fill: float, radius: float = RADIUS, n_fs: int = N_FS_LATERAL,
                  tol: float = TOL) -> ModeSet:
    """Lateral (y) modes of the cross-section excited by a lateral translation: the
    antisymmetric modes, enough for the left-out mass fraction to be <= tol."""
    st, seg = _solver(float(fill), float(radius), int(n_fs))
    lam, v, parity, s = st.modes(0.0)
    odd = (parity < 0) & (lam > 0)
    lam, v = lam[odd], v[:, odd]
    mu = lam * (v.T @ (st.mass @ st.y)) ** 2 / seg.area
    total = float(st.y @ s @ st.y) / seg.area
    keep = _truncate(mu, total, tol)
    static = float(st.y @ st.mass @ st.y) / seg.area
    return ModeSet("lateral", float(fill), float(radius), math.nan,
                   _frozen(np.sqrt(G * lam[:keep])), _frozen(mu[:keep]),
                   _frozen(np.zeros(keep, int)), _frozen(np.arange(keep)),
                   total, total - float(mu[:keep].sum()), static, int(n_fs))


def longitudinal_tail_bounds(seg: Segment, length: float, j_cap: int = 4000) -> np.ndarray:
    """tail[J] (J = 0 .. j_cap): an upper bound on the summed mass fraction of all
    longitudinal modes with j > J.

    Per harmonic, sum_n mu_{j,n} = 8 E_j / (k^4 L^2 A) with E_j = 1^T S(k) 1 the minimum of
    int |grad u|^2 + k^2 u^2 over u = 1 on the free surface (Dirichlet principle); the trial
    u = e^{k (z - zs)} gives E_j <= 2 k^2 int w(z) e^{2 k (z - zs)} dz with w(z) =
    2 sqrt(R^2 - z^2) the liquid's width (-> 2 b k for large k). Beyond j_cap, w <= 2R gives
    E_j <= 2 R k and sum_{j > j_cap} (2j - 1)^-3 <= 1 / (4 (2 j_cap - 1)^2).
    """
    r, zs, a, h = seg.radius, seg.zs, seg.area, seg.depth
    k = (2 * np.arange(1, j_cap + 1) - 1) * math.pi / length
    x, wq = np.polynomial.legendre.leggauss(64)
    top = np.minimum(h, 40.0 / k)[:, None]  # below 40/k the weight is < e^-80
    t = 0.5 * (x[None, :] + 1.0) * top  # depth below the free surface
    z = zs - t
    width = 2.0 * np.sqrt(np.maximum(r * r - z * z, 0.0))
    integral = 0.5 * top[:, 0] * np.sum(wq * width * np.exp(-2.0 * k[:, None] * t), axis=1)
    per_j = 8.0 * 2.0 * k**2 * integral / (k**4 * length**2 * a)
    beyond = 16.0 * r / (length**2 * a) * (length / math.pi) ** 3 / (4.0 * (2 * j_cap - 1) ** 2)
    return np.concatenate([np.cumsum(per_j[::-1])[::-1], [0.0]]) + beyond


@functools.lru_cache(maxsize=64)
def longitudinal_modes(fill: float, radius: float = RADIUS, length: float = LENGTH,
                       n_fs: int = N_FS_LONGITUDINAL, tol: float = TOL) -> ModeSet:
    """Longitudinal (x) modes excited by an x translation of the tank with flat ends: for
    each harmonic k = (2j-1) pi / L the y-even cross-section modes of the modified problem.
    Harmonics j <= J are solved, J the first with a tail bound (longitudinal_tail_bounds)
    <= tol/2; of their modes, the fewest (largest mass fractions first) such that the
    left-out mass fraction, tail bound included, is <= tol."""
    st, seg = _solver(float(fill), float(radius), int(n_fs))
    length = float(length)
    if not length > 0.0:
        raise ValueError(f"length must be positive, got {length}")
    tails = longitudinal_tail_bounds(seg, length)
    j_max = int(np.flatnonzero(tails <= 0.5 * tol)[0])
    # Only the y-even modes are excited: solve in the even subspace, v = P u with
    # P = (e_i + e_mirror(i)) / sqrt(2) (the middle node: e_i), half the size.
    nfs = len(st.y)
    half = nfs // 2
    p_even = np.zeros((nfs, half + 1))
    p_even[np.arange(half), np.arange(half)] = math.sqrt(0.5)
    p_even[st.mirror[:half], np.arange(half)] = math.sqrt(0.5)
    p_even[half, half] = 1.0
    m_even = p_even.T @ st.mass @ p_even
    ones = np.ones(nfs)
    m1 = p_even.T @ (st.mass @ ones)
    omega, mu, jj, nn = [], [], [], []
    total = float(tails[j_max])
    for j in range(1, j_max + 1):
        k = (2 * j - 1) * math.pi / length
        s = st.dtn(k)
        lam, v = generalized_eigh(p_even.T @ s @ p_even, m_even)
        c = 8.0 / (k**4 * length**2 * seg.area)
        omega.append(np.sqrt(G * np.maximum(lam, 0.0)))
        mu.append(c * lam * (v.T @ m1) ** 2)
        jj.append(np.full(len(lam), j))
        nn.append(np.arange(len(lam)))
        total += c * float(ones @ s @ ones)
    omega, mu, jj, nn = (np.concatenate(x) for x in (omega, mu, jj, nn))
    # The fewest modes: the largest mass fractions first, until the rest is <= tol.
    by_mass = np.argsort(-mu, kind="stable")
    keep = by_mass[:_truncate(mu[by_mass], total, tol)]
    truncation = total - float(mu[keep].sum())
    omega, mu, jj, nn = omega[keep], mu[keep], jj[keep], nn[keep]
    order = np.argsort(omega, kind="stable")
    static = seg.half_width * length**2 / (6.0 * seg.area)
    return ModeSet("longitudinal", float(fill), float(radius), length,
                   _frozen(omega[order]), _frozen(mu[order]), _frozen(jj[order]),
                   _frozen(nn[order]),
                   total, truncation, static, int(n_fs))


def modes(fill: float, direction: str, radius: float = RADIUS, length: float = LENGTH,
          n_fs: int | None = None, tol: float = TOL) -> ModeSet:
    """The modes excited by a translation along `direction` ('lateral', 'longitudinal' or
    'vertical'; the vertical set is empty: a vertical translation excites no mode linearly).
    n_fs None: the direction's default mesh."""
    if direction == "lateral":
        n = N_FS_LATERAL if n_fs is None else int(n_fs)
        return lateral_modes(float(fill), float(radius), n, float(tol))
    if direction == "longitudinal":
        n = N_FS_LONGITUDINAL if n_fs is None else int(n_fs)
        return longitudinal_modes(float(fill), float(radius), float(length), n, float(tol))
    if direction == "vertical":
        segment(fill, radius)
        empty = _frozen(np.zeros(0))
        none = _frozen(np.zeros(0, int))
        return ModeSet("vertical", float(fill), float(radius), float(length), empty, empty,
                       none, none, 0.0, 0.0, 0.0, 0)
    raise ValueError(f"direction must be one of {DIRECTIONS}, got {direction!r}")


# --------------------------------------------------------------------------------------------
# Responses


def transmissibility(fill: float, direction: str, freq_hz, radius: float = RADIUS,
                     length: float = LENGTH, **kw):
    """Steady harmonic force amplitude per rigid inertia force, |F| / (m a) =
    |1 - sum_n mu_n omega^2 / (omega^2 - omega_n^2)| for a tank translation of acceleration
    amplitude a at the frequency freq_hz (scalar or array); inf at a resonance."""
    ms = modes(fill, direction, radius, length, **kw)
    w = 2.0 * math.pi * np.asarray(freq_hz, dtype=float)
    w2 = w[..., None] ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        r = 1.0 - np.sum(ms.mass_fraction * w2 / (w2 - ms.omega**2), axis=-1)
    r = np.where(np.isnan(r), np.inf, r)
    out = np.abs(r)
    return float(out) if out.ndim == 0 else out


def step_response(fill: float, direction: str, t, ramp_time: float = 0.0,
                  radius: float = RADIUS, length: float = LENGTH, **kw):
    """Force per m a after the tank's acceleration is raised from 0 to a at t = 0.

    ramp_time = 0: a step, 1 - sum_n mu_n cos(omega_n t) for t >= 0.
    ramp_time = T > 0: the acceleration rises linearly over [0, T]; the response is the
    step response convolved with the ramp's rate a/T on [0, T]:
    (1/T) [t_e - sum_n mu_n (sin(omega_n t) - sin(omega_n (t - t_e))) / omega_n],
    t_e = min(t, T). Zero for t < 0. (Force that the tank exerts on the liquid; the force
    of the liquid on the tank is its negative.)
    """
    ms = modes(fill, direction, radius, length, **kw)
    t = np.asarray(t, dtype=float)
    tt = np.maximum(t, 0.0)[..., None]
    w, mu = ms.omega, ms.mass_fraction
    if ramp_time < 0.0:
        raise ValueError("ramp_time must be >= 0")
    if ramp_time == 0.0:
        r = 1.0 - np.sum(mu * np.cos(w * tt), axis=-1)
    else:
        te = np.minimum(tt, ramp_time)
        r = (te[..., 0] - np.sum(mu * (np.sin(w * tt) - np.sin(w * (tt - te))) / w,
                                 axis=-1)) / ramp_time
    r = np.where(t < 0.0, 0.0, r)
    return float(r) if r.ndim == 0 else r


def mode_table(fills=TABLE_FILLS, radius: float = RADIUS, length: float = LENGTH,
               n_fs_lateral: int = N_FS_LATERAL, n_fs_longitudinal: int = N_FS_LONGITUDINAL,
               tol: float = TOL) -> dict:
    """Sloshing frequencies and masses, a JSON-ready dict: for each fill, for the lateral
    and the longitudinal direction, the modes (frequency [Hz], mass fraction = modal mass
    per liquid mass, indices j and n as in ModeSet) and the sums (of the listed modes, of all
    modes, and the left-out share). omega^2 R / g and the pendulum lengths g / omega^2 follow
    from the frequencies."""
    out = {"radius_m": float(radius), "length_m": float(length), "g": G,
           "n_fs_lateral": int(n_fs_lateral), "n_fs_longitudinal": int(n_fs_longitudinal),
           "tol": float(tol), "fills": []}
    n_fs = {"lateral": int(n_fs_lateral), "longitudinal": int(n_fs_longitudinal)}
    for fill in fills:
        seg = segment(fill, radius)
        row = {"fill": float(fill), "depth_m": seg.depth, "area_m2": seg.area,
               "free_surface_half_width_m": seg.half_width}
        for direction in ("lateral", "longitudinal"):
            ms = modes(fill, direction, radius, length, n_fs[direction], tol)
            row[direction] = {
                "freq_hz": [float(x) for x in ms.freq_hz],
                "mass_fraction": [float(x) for x in ms.mass_fraction],
                "j": [int(x) for x in ms.j],
                "n": [int(x) for x in ms.n],
                "sum_mass_fraction": float(ms.mass_fraction.sum()),
                "total_mass_fraction": ms.total,
                "truncation": ms.truncation,
            }
        out["fills"].append(row)
    return out
