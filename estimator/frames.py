"""Rotations in the estimator's convention (DESIGN.md, "Frames and units").

Body frame "udb": x = left wing, y = nose, z = down. Earth frame: x = West, y = North,
z = Down. ``R_earth_body`` maps body vectors to earth vectors (v_earth = R v_body); stored
row-major as r0..r8, so row k is earth axis k seen in body axes.

All functions are vectorised: a leading batch dimension ``(..., 3, 3)`` is allowed.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

# Constant frame changes (each maps the *source* frame's coordinates into ours).
# Earth: ENU -> WND and NED -> WND. Body: FLU (x fwd, y left, z up) and FRD -> udb.
C_WND_ENU = np.array([[-1.0, 0, 0], [0, 1, 0], [0, 0, -1]])
C_WND_NED = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
C_UDB_FLU = np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]])
C_UDB_FRD = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])


def skew(v: FloatArray) -> FloatArray:
    """[v]×, the cross-product matrix: skew(v) @ u == cross(v, u). v: (..., 3)."""
    v = np.asarray(v, dtype=np.float64)
    z = np.zeros_like(v[..., 0])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], -1),
            np.stack([v[..., 2], z, -v[..., 0]], -1),
            np.stack([-v[..., 1], v[..., 0], z], -1),
        ],
        -2,
    )


def exp_so3(theta: FloatArray) -> FloatArray:
    """Rodrigues: rotation matrix exp([θ]×) of rotation vector θ (..., 3), rad."""
    theta = np.asarray(theta, dtype=np.float64)
    angle = np.linalg.norm(theta, axis=-1)[..., None, None]
    small = angle < 1e-8
    safe = np.where(small, 1.0, angle)
    a = np.where(small, 1.0 - angle**2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - angle**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    k = skew(theta)
    return np.eye(3) + a * k + b * (k @ k)


def log_so3(R: FloatArray) -> FloatArray:
    """Rotation vector θ (..., 3) with exp_so3(θ) == R, |θ| <= π."""
    R = np.asarray(R, dtype=np.float64)
    w = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1
    )
    cos = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    sin = 0.5 * np.linalg.norm(w, axis=-1)
    angle = np.arctan2(sin, cos)
    out = np.empty_like(w)
    regular = sin > 1e-6
    scale = np.where(regular, angle / np.where(regular, 2 * sin, 1.0), 0.5 + angle**2 / 12.0)
    out[...] = w * scale[..., None]
    near_pi = (~regular) & (cos < 0)
    if np.any(near_pi):
        # θ ≈ π: axis from the symmetric part (R + I)/2 = n nᵀ.
        Rp = R[near_pi]
        S = (Rp + np.eye(3)) / 2.0
        col = np.argmax(np.diagonal(S, axis1=-2, axis2=-1), axis=-1)
        n = S[np.arange(len(col)), :, col]
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        sign = np.sign(np.einsum("...i,...i->...", n, w[near_pi]))
        sign[sign == 0] = 1.0
        out[near_pi] = n * (angle[near_pi] * sign)[..., None]
    return out


def rot_x(angle: FloatArray | float) -> FloatArray:
    """Rotation about x by ``angle`` rad (right-handed)."""
    return exp_so3(np.stack(np.broadcast_arrays(angle, 0.0, 0.0), -1).astype(np.float64))


def rot_y(angle: FloatArray | float) -> FloatArray:
    """Rotation about y by ``angle`` rad (right-handed)."""
    return exp_so3(np.stack(np.broadcast_arrays(0.0, angle, 0.0), -1).astype(np.float64))


def rot_z(angle: FloatArray | float) -> FloatArray:
    """Rotation about z by ``angle`` rad (right-handed). In our earth frame z is Down, so a
    positive angle turns the nose clockwise seen from above (heading increases)."""
    return exp_so3(np.stack(np.broadcast_arrays(0.0, 0.0, angle), -1).astype(np.float64))


def orthonormalize(R: FloatArray) -> FloatArray:
    """Nearest rotation matrix (the orthogonal polar factor) of each (..., 3, 3) matrix.

    Estimator outputs are close to orthonormal (the linear update leaves them ~1e-3 short), so
    a few Newton-Schulz steps X <- X(3I - XᵀX)/2 converge quadratically to the polar factor,
    vectorised and ~20x faster than an SVD per matrix; matrices far from a rotation (or
    reflections) take the SVD.
    """
    X = np.array(R, dtype=np.float64)
    eye = np.eye(3)
    gram = np.swapaxes(X, -1, -2) @ X
    near = np.abs(gram - eye).max(axis=(-2, -1)) < 0.1
    near &= np.linalg.det(X) > 0
    if np.all(near):
        for _ in range(4):  # deviation 0.1 -> 1e-2 -> 1e-4 -> 1e-8 -> 1e-16
            X = X @ (3.0 * eye - np.swapaxes(X, -1, -2) @ X) / 2.0
        return X
    out = np.empty_like(X)
    if np.any(near):
        out[near] = orthonormalize(X[near])
    far = ~near
    u, _, vt = np.linalg.svd(X[far])
    d = np.sign(np.linalg.det(u @ vt))
    u[..., :, -1] *= d[..., None]
    out[far] = u @ vt
    return out


def rows_to_matrices(r: FloatArray) -> FloatArray:
    """(N, 9) row-major r0..r8 -> (N, 3, 3)."""
    return np.asarray(r, dtype=np.float64).reshape(-1, 3, 3)


def euler_deg(R: FloatArray) -> FloatArray:
    """(roll, pitch, heading) in degrees as MatrixPilot reports them, R normalized first.

    roll = −atan2(r6, r8), pitch = −atan2(r7, hypot(r6, r8)), heading (clockwise from north,
    in [0, 360)) = −atan2(r1, r4).
    """
    R = orthonormalize(R)
    r1, r4, r6, r7, r8 = R[..., 0, 1], R[..., 1, 1], R[..., 2, 0], R[..., 2, 1], R[..., 2, 2]
    roll = -np.arctan2(r6, r8)
    pitch = -np.arctan2(r7, np.hypot(r6, r8))
    heading = np.mod(np.degrees(-np.arctan2(r1, r4)), 360.0)
    heading = np.where(heading >= 360.0, heading - 360.0, heading)  # mod of -0.0...1 rounds up
    return np.stack([np.degrees(roll), np.degrees(pitch), heading], -1)


def from_euler_deg(roll: FloatArray, pitch: FloatArray, heading: FloatArray) -> FloatArray:
    """Inverse of :func:`euler_deg`: R_earth_body = Rz(heading) Ry(roll)·Rx(pitch)-style.

    Built so that ``euler_deg(from_euler_deg(r, p, h)) == (r, p, h)`` away from |pitch| = 90°:
    heading about earth Down, then pitch (nose up) about the left wing x, then roll about the
    nose (y).
    """
    h, p, r = (np.radians(np.asarray(a, dtype=np.float64)) for a in (heading, pitch, roll))
    return rot_z(h) @ rot_x(-p) @ rot_y(r)


def tilt_error_deg(R_est: FloatArray, R_true: FloatArray) -> FloatArray:
    """Angle between estimated and true earth vertical, degrees. Both (N, 3, 3); the estimate
    is projected onto the nearest rotation first."""
    d_est = orthonormalize(R_est)[..., 2, :]
    d_true = R_true[..., 2, :]
    cross = np.linalg.norm(np.cross(d_est, d_true), axis=-1)
    dot = np.einsum("...i,...i->...", d_est, d_true)
    return np.degrees(np.arctan2(cross, dot))


def heading_error_deg(R_est: FloatArray, R_true: FloatArray) -> FloatArray:
    """Signed heading error in degrees, (−180, 180]: the rotation about earth Down that
    takes the true attitude to the estimate (positive = estimate turned clockwise from above).

    Uses the earth-frame error rotation E = R_est R_trueᵀ (R_est normalized first), so it is
    defined for any attitude, including a board on its side.
    """
    E = orthonormalize(R_est) @ np.swapaxes(R_true, -1, -2)
    return np.degrees(np.arctan2(E[..., 1, 0] - E[..., 0, 1], E[..., 0, 0] + E[..., 1, 1]))


def quat_wxyz_to_matrix(q: FloatArray) -> FloatArray:
    """Unit quaternions (..., 4) w,x,y,z (Hamilton, active) -> rotation matrices (..., 3, 3)."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def matrix_to_quat_wxyz(R: FloatArray) -> FloatArray:
    """Rotation matrices (..., 3, 3) -> unit quaternions w,x,y,z with w >= 0."""
    R = orthonormalize(R)
    theta = log_so3(R)
    angle = np.linalg.norm(theta, axis=-1, keepdims=True)
    axis = np.where(angle > 1e-12, theta / np.where(angle > 1e-12, angle, 1.0), 0.0)
    q = np.concatenate([np.cos(angle / 2), axis * np.sin(angle / 2)], -1)
    return q * np.where(q[..., :1] < 0, -1.0, 1.0)
