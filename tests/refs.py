"""Independent reference formulas for the tests, written from the equations and their sources
(docs/physics.md), not from the package."""

import numpy as np
from scipy.special import dawsn


def lee_radok_constant_rate(t, rate, g0, alphas, taus):
    """§11.2: Phi(t) = v^{3/2}[G_inf t^{3/2} + sum G_i 1.5 tau^{3/2} (y - D(y))]."""
    t = np.asarray(t, dtype=float)
    ginf = g0 * (1.0 - sum(alphas))
    out = ginf * t**1.5
    for a, tau in zip(alphas, taus, strict=True):
        y = np.sqrt(t / tau)
        out = out + a * g0 * 1.5 * tau**1.5 * (y - dawsn(y))
    return rate**1.5 * out


def hertz(e, nu, r_eff, delta, wall=False):
    """Hertz force (4/3) E* sqrt(R) delta^{3/2}: E* = E/(2(1-nu^2)) pair, E/(1-nu^2) rigid wall."""
    e_star = e / (1 - nu**2) if wall else e / (2 * (1 - nu**2))
    return 4.0 / 3.0 * e_star * np.sqrt(r_eff) * np.maximum(delta, 0.0) ** 1.5


def series(a, b):
    return 1.0 / (1.0 / a + 1.0 / b)


def thin_layer_constant_rate(t, rate, g0, alphas, taus):
    """D20 at h = v t: int_0^t G(t - s) d(h^3)/ds ds = v^3 [G_inf t^3 + sum G_i 3 I_i(t)],
    I_i = int_0^t s^2 exp(-(t - s)/tau_i) ds = tau t^2 - 2 tau^2 t + 2 tau^3 (1 - exp(-t/tau))
    (two integrations by parts)."""
    t = np.asarray(t, dtype=float)
    ginf = g0 * (1.0 - sum(alphas))
    out = ginf * t**3
    for a, tau in zip(alphas, taus, strict=True):
        out = out + a * g0 * 3.0 * (tau * t**2 - 2 * tau**2 * t - 2 * tau**3 * np.expm1(-t / tau))
    return rate**3 * out


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def sphere_contact_stiffness(normals, distances, normal_forces, shears, k_n, k_t, arm, twist):
    """The linearised generalised force on a sphere held by contacts (docs/physics.md 10.2): A
    (6, 6) with (force, torque) = A (u, phi) about a balanced state, u its displacement, phi its
    small rotation, every other body held. Contact k: unit normal n_k from the sphere towards the
    other body, whose centre is D_k away (inf: a plane, whose normal does not turn), normal force
    -F_k n_k on the sphere, stored tangential force S_k on it (S_k . n_k = 0), normal stiffness
    k_n, tangential k_t, lever arm `arm` to the contact point, twist factor `twist` (the stored
    vectors turn by twist n_k . phi about n_k: 1/2 for D18 with a held partner, 0 without). Terms:
      dn_k = -P_k u / D_k (P = I - n n^T): the normal turns as the sphere moves;
      d(-F n) = -k_n n (n . u) - F dn (the geometric stiffness of a pressing contact);
      dS = -n (S . dn)                   (the minimal rotation keeps S in the tangent plane)
           + twist (n . phi) n x S       (the twist)
           - k_t P (u + phi x arm n)     (the spring on the slip of the contact point);
      torque arm n x S: d = arm (dn x S + n x dS).
    The sphere's motion M q'' = A q diverges at sqrt(lambda) for each real lambda > 0 of M^-1 A."""
    a_mat = np.zeros((6, 6))
    for n, dist, f, s in zip(normals, distances, normal_forces, shears, strict=True):
        n, s = np.asarray(n, dtype=float), np.asarray(s, dtype=float)
        p = np.eye(3) - np.outer(n, n)
        dn_du = -p / dist if np.isfinite(dist) else np.zeros((3, 3))
        ds_du = -np.outer(n, s @ dn_du) - k_t * p
        ds_dphi = twist * np.outer(np.cross(n, s), n) + k_t * p @ _skew(arm * n)
        a_mat[:3, :3] += -k_n * np.outer(n, n) - f * dn_du + ds_du
        a_mat[:3, 3:] += ds_dphi
        a_mat[3:, :3] += arm * (-_skew(s) @ dn_du + _skew(n) @ ds_du)
        a_mat[3:, 3:] += arm * _skew(n) @ ds_dphi
    return a_mat


def divergence_rate(a_mat, mass, inertia):
    """The fastest exponential growth [1/s] of M q'' = A q, M = diag(m, m, m, I, I, I): the
    largest real part of sqrt(lambda) over the eigenvalues lambda of M^-1 A (0: none grows)."""
    m = np.diag([mass] * 3 + [inertia] * 3)
    lam = np.linalg.eigvals(np.linalg.solve(m, a_mat)).astype(complex)
    return float(np.max(np.sqrt(lam).real))
