"""Image Jacobians of the book's vision-based controllers (vision.md §3), errata applied.

Conventions (each function says which):

- (9.15) is d f / d r for a point that moves as p' = v + omega x p in the camera frame (a fixed
  camera watching a moving target).  An onboard camera with twist (v, omega) looking at a static
  scene sees p' = -(v + omega x p), i.e. the matrix with the opposite sign (see :mod:`.ibvs`).
- Pinhole camera frame: z along the optical axis, image x_im = l_f x / z, y_im = l_f y / z (9.5).
"""
from __future__ import annotations

import numpy as np


def skew_s(p: np.ndarray) -> np.ndarray:
    """S(p) of (9.4b): S(p) omega = omega x p."""
    x, y, z = np.asarray(p, dtype=float)
    return np.array([[0.0, z, -y], [-z, 0.0, x], [y, -x, 0.0]])


def point_jacobian(x_im: float, y_im: float, z: float, l_f: float = 1.0) -> np.ndarray:
    """(9.15): the 2x6 image Jacobian of a point at depth z seen at (x_im, y_im), for the twist
    [v; omega] with p' = v + omega x p (= J_c (9.13b) times J_0 = [I S(p)] (9.4a))."""
    x, y = float(x_im), float(y_im)
    return np.array([
        [l_f / z, 0.0, -x / z, -x * y / l_f, (l_f * l_f + x * x) / l_f, -y],
        [0.0, l_f / z, -y / z, -(l_f * l_f + y * y) / l_f, x * y / l_f, x],
    ])


def stacked_point_jacobian(points_im: np.ndarray, depths, l_f: float = 1.0) -> np.ndarray:
    """(10.60a): the (2k x 6) stack of (9.15) blocks, rows ordered x_1, y_1, x_2, y_2, ..."""
    pts = np.asarray(points_im, dtype=float).reshape(-1, 2)
    z = np.broadcast_to(np.asarray(depths, dtype=float), (len(pts),))
    return np.vstack([point_jacobian(p[0], p[1], zi, l_f) for p, zi in zip(pts, z)])


# ---------------------------------------------------------------------- Example 9.1 (pan camera)
def pan_camera_image_jacobian(f: np.ndarray, x_c: np.ndarray, l_f: float = 1.0) -> np.ndarray:
    """(9.21): rows [-f_m / x_m, l_f / x_m, (l_f^2 + f_m^2) / l_f, 0] for the 1-D features
    f_m = l_f y_m / x_m (9.17) of points at depth x_m, and the row [0, 0, 0, 1] for psi."""
    f = np.asarray(f, dtype=float).ravel()
    x = np.asarray(x_c, dtype=float).ravel()
    rows = np.column_stack([-f / x, l_f / x, (l_f * l_f + f * f) / l_f, np.zeros_like(f)])
    return np.vstack([rows, [0.0, 0.0, 0.0, 1.0]])


def pan_camera_platform_jacobian(phi: float, psi: float, L1: float, L2: float) -> np.ndarray:
    """(9.24b) with the erratum of vision.md §3.3: entry (1,3) is -L1 sin(psi) (printed +)."""
    c, s = np.cos(phi + psi), np.sin(phi + psi)
    return np.array([
        [-c, -s, -L1 * np.sin(psi), 0.0],
        [s, -c, -(L1 * np.cos(psi) + L2), -L2],
        [0.0, 0.0, -1.0, -1.0],
        [0.0, 0.0, 0.0, 1.0],
    ])


def pan_camera_target(state: np.ndarray, d: float, L1: float, L2: float) -> np.ndarray:
    """The target frame S in the camera frame C, (x_s^c, y_s^c, phi_s^c), of the robot state
    (x_0, y_0, phi, psi): (9.23) solved for it (phi_s^c = -(phi + psi); the first two rows are
    linear in x_s^c, y_s^c)."""
    x0, y0, phi, psi = np.asarray(state, dtype=float)
    ps = -(phi + psi)
    c, s = np.cos(ps), np.sin(ps)
    rhs = np.array([x0 - d + L1 * np.cos(ps + psi) + L2 * c, y0 - L1 * np.sin(ps + psi) - L2 * s])
    a = np.array([[-c, -s], [s, -c]])
    xs, ys = np.linalg.solve(a, rhs)
    return np.array([xs, ys, ps])


def pan_camera_features(state: np.ndarray, marks_s: np.ndarray, d: float, L1: float, L2: float,
                        l_f: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Full forward model of Example 9.1: the features f_m = l_f y_m^c / x_m^c (9.17) of the
    target points ``marks_s`` (k, 2) given in S, via (9.16); returns (f, x_m^c)."""
    xs, ys, ps = pan_camera_target(state, d, L1, L2)
    m = np.asarray(marks_s, dtype=float).reshape(-1, 2)
    c, s = np.cos(ps), np.sin(ps)
    xm = xs + m[:, 0] * c - m[:, 1] * s
    ym = ys + m[:, 0] * s + m[:, 1] * c
    return l_f * ym / xm, xm


def pan_camera_jacobian(state: np.ndarray, marks_s: np.ndarray, d: float, L1: float, L2: float,
                        l_f: float = 1.0) -> np.ndarray:
    """J_im = J_im^c J_0 (9.25b): d [f_D, f_E, f_F, psi] / d [x_0, y_0, phi, psi]."""
    f, xm = pan_camera_features(state, marks_s, d, L1, L2, l_f)
    return pan_camera_image_jacobian(f, xm, l_f) @ pan_camera_platform_jacobian(state[2], state[3], L1, L2)


# ---------------------------------------------------------------------- 9.7 (downward camera line)
def ground_line_jacobian(theta: float, mu: float, h_theta: float = 0.0) -> np.ndarray:
    """(9.84b)/(9.85a): d [rho, theta] / d [v, omega] for the line features of a downward camera
    (rho = mu times the signed distance of the line from the camera, theta its direction in
    the robot frame); ``h_theta`` = mu l sin(zeta + theta - gamma) for a camera off the axle."""
    return np.array([[mu * np.sin(theta), h_theta], [0.0, -1.0]])


# ---------------------------------------------------------------------- 9.9 (central catadioptric)
def catadioptric_point_jacobian(p: np.ndarray, zeta: float) -> np.ndarray:
    """(9.125a): d [x / w, -y / w] / d p with w = z + zeta rho, rho = |p| (Barreto's model, the
    y axis flipped)."""
    x, y, z = np.asarray(p, dtype=float)
    rho = np.sqrt(x * x + y * y + z * z)
    k = 1.0 / (rho * (z + zeta * rho) ** 2)
    return k * np.array([
        [rho * z + zeta * (y * y + z * z), -zeta * x * y, -x * (rho + zeta * z)],
        [zeta * x * y, -(rho * z + zeta * (x * x + z * z)), y * (rho + zeta * z)],
    ])


def catadioptric_factors(p: np.ndarray, zeta: float) -> tuple[np.ndarray, np.ndarray]:
    """(9.127b, c): J_a (2x2) and J_c (2x3) with J_a J_c = (9.125a); J_a = I for zeta = 0."""
    x, y, z = np.asarray(p, dtype=float)
    rho = np.sqrt(x * x + y * y + z * z)
    k = 1.0 / (rho * (z + zeta * rho) ** 2)
    ja = k * np.array([[z * (rho * z + zeta * (y * y + z * z)), zeta * x * y * z],
                       [zeta * x * y * z, z * (rho * z + zeta * (x * x + z * z))]])
    jc = np.array([[1.0 / z, 0.0, -x / z ** 2], [0.0, -1.0 / z, y / z ** 2]])
    return ja, jc


def catadioptric_screw_jacobian(p: np.ndarray, zeta: float) -> np.ndarray:
    """(9.124b): J_i J_0(p), the 2x6 Jacobian for the twist [v; omega] with p' = v + omega x p
    (compute it so rather than from the misprinted (9.126), vision.md §3.13)."""
    p = np.asarray(p, dtype=float)
    return catadioptric_point_jacobian(p, zeta) @ np.hstack([np.eye(3), skew_s(p)])


# ---------------------------------------------------------------------- Example 9.5 (hyperbolic)
def hyperbolic_image(P: np.ndarray, p: float, q: float, l_f: float) -> np.ndarray:
    """(9.129): (x, y) = mu (X, Y), mu = l_f (p^2 - c^2) / ((p^2 + c^2) Z - 2 p c |P|)."""
    X, Y, Z = np.asarray(P, dtype=float)
    c = np.hypot(p, q)
    mu = l_f * (p * p - c * c) / ((p * p + c * c) * Z - 2.0 * p * c * np.sqrt(X * X + Y * Y + Z * Z))
    return mu * np.array([X, Y])


def hyperbolic_jacobians(P: np.ndarray, p: float, q: float, l_f: float) -> tuple[np.ndarray, np.ndarray]:
    """(9.132a, b): (J_0v, J_0omega) with (x', y') = J_0v v + J_0omega omega for the camera
    motion P' = -(omega x P + v); alpha = p^2 + c^2, beta = l_f (p^2 - c^2),
    gamma = -2pc / (beta |P|), lambda = 1 / mu."""
    P = np.asarray(P, dtype=float)
    X, Y, Z = P
    c2 = p * p + q * q
    c = np.sqrt(c2)
    alpha, beta = p * p + c2, l_f * (p * p - c2)
    norm = np.linalg.norm(P)
    gamma = -2.0 * p * c / (beta * norm)
    x, y = hyperbolic_image(P, p, q, l_f)
    lam = (alpha * Z - 2.0 * p * c * norm) / beta
    ab = alpha / beta
    jv = (1.0 / lam) * np.array([
        [-1.0 + gamma * lam * x * x, gamma * lam * x * y, ab * x + gamma * x * Z],
        [gamma * lam * x * y, -1.0 + gamma * lam * y * y, ab * y + gamma * y * Z],
    ])
    jw = np.array([[ab * x * y, -Z / lam - ab * x * x, y], [Z / lam + ab * y * y, -ab * x * y, -x]])
    return jv, jw
