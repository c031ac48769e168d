"""Object orientation: Z-Y-Z Euler angles (eq. 6-8) and SO(3) errors, in numpy
and scalars (tests/test_kinematics.py checks them against Drake's rotation types)."""
import math

import numpy as np
from numba import njit


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotation_from_zyz(xi) -> np.ndarray:
    """R = Rz(phi) Ry(theta) Rz(psi), xi = [phi, theta, psi] (rad)."""
    phi, theta, psi = xi
    return rot_z(phi) @ rot_y(theta) @ rot_z(psi)


def zyz_from_rotation(R) -> np.ndarray:
    """[phi, theta, psi] with theta in [0, pi]; at theta = 0 or pi (the
    singularity) phi is set to 0 and psi takes the whole rotation about z."""
    R = np.asarray(R, float)
    theta = np.arccos(np.clip(R[2, 2], -1.0, 1.0))
    if np.sin(theta) < 1e-9:
        return np.array([0.0, theta, np.arctan2(R[1, 0], R[0, 0]) if R[2, 2] > 0
                         else np.arctan2(-R[1, 0], -R[0, 0])])
    return np.array([np.arctan2(R[1, 2], R[0, 2]), theta, np.arctan2(R[2, 1], -R[2, 0])])


def Pi(xi) -> np.ndarray:
    """Eq. 8: body-frame angular velocity w_B = Pi(xi) xi' for Z-Y-Z angles.
    Singular (det = -sin theta) at theta = 0, the upright orientation."""
    _, theta, psi = xi
    st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(psi), np.cos(psi)
    return np.array([[-st * cp, sp, 0.0], [st * sp, cp, 0.0], [ct, 0.0, 1.0]])


def T_o(xi) -> np.ndarray:
    """Eq. 7: [v; w_B] = T_o(xi) [p'; xi'] (6 x 6)."""
    T = np.eye(6)
    T[3:, 3:] = Pi(xi)
    return T


def rotation_log(R) -> np.ndarray:
    """Rotation vector (axis x angle, rad, angle in [0, pi]) of R: through its
    unit quaternion (Shepperd's branch on the largest of w, x, y, z), then
    angle = 2 atan2(|v|, w), which stays accurate at small angles where
    acos((tr R - 1) / 2) loses half the digits. Drake's ToAngleAxis to
    rounding, compiled (the object controller needs it every step)."""
    return _rotation_log(np.asarray(R, float).reshape(3, 3))


@njit(cache=True)
def _rotation_log(R):
    a, b, c, d, e, f, g, h, i = (R[0, 0], R[0, 1], R[0, 2], R[1, 0], R[1, 1], R[1, 2],
                                 R[2, 0], R[2, 1], R[2, 2])
    tr = a + e + i
    if tr >= max(a, e, i):
        w = 0.5 * math.sqrt(1.0 + tr)
        x, y, z = (h - f) / (4 * w), (c - g) / (4 * w), (d - b) / (4 * w)
    elif a >= e and a >= i:
        x = 0.5 * math.sqrt(1.0 + a - e - i)
        w, y, z = (h - f) / (4 * x), (b + d) / (4 * x), (c + g) / (4 * x)
    elif e >= i:
        y = 0.5 * math.sqrt(1.0 - a + e - i)
        w, x, z = (c - g) / (4 * y), (b + d) / (4 * y), (f + h) / (4 * y)
    else:
        z = 0.5 * math.sqrt(1.0 - a - e + i)
        w, x, y = (d - b) / (4 * z), (c + g) / (4 * z), (f + h) / (4 * z)
    if w < 0:                       # the same rotation, with the angle in [0, pi]
        w, x, y, z = -w, -x, -y, -z
    norm_v = math.sqrt(x * x + y * y + z * z)
    if norm_v == 0.0:
        return np.zeros(3)
    scale = 2.0 * math.atan2(norm_v, w) / norm_v
    return np.array([scale * x, scale * y, scale * z])


def rotation_exp(r) -> np.ndarray:
    """R = exp([r x]) of a rotation vector r (rad)."""
    return _rotation_exp(np.asarray(r, float).reshape(3))


@njit(cache=True)
def _rotation_exp(r):
    x, y, z = r[0], r[1], r[2]
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-12:
        return np.eye(3)
    # Rodrigues' formula in scalars (AngleAxis's matrix to rounding): the object
    # controller needs it every step.
    x, y, z = x / angle, y / angle, z / angle
    s, c = math.sin(angle), math.cos(angle)
    t = 1.0 - c
    return np.array([[c + t * x * x, t * x * y - s * z, t * x * z + s * y],
                     [t * x * y + s * z, c + t * y * y, t * y * z - s * x],
                     [t * x * z - s * y, t * y * z + s * x, c + t * z * z]])


def orientation_error(R, R_d) -> np.ndarray:
    """e_R = log(R R_d^T) (rad, world frame): the rotation taking R_d to R."""
    return rotation_log(np.asarray(R) @ np.asarray(R_d).T)


def quaternion_to_rotation(wxyz) -> np.ndarray:
    """R of a (not necessarily unit) quaternion [w, x, y, z], Drake's order."""
    return _quaternion_to_rotation(np.asarray(wxyz, float).reshape(4))


@njit(cache=True)
def _quaternion_to_rotation(wxyz):
    # Closed form (Drake's RotationMatrix(Quaternion) to rounding): the sensor
    # and the object controller need it every step.
    w, x, y, z = wxyz[0], wxyz[1], wxyz[2], wxyz[3]
    s = 2.0 / (w * w + x * x + y * y + z * z)
    wx, wy, wz, xx, xy, xz = s * w * x, s * w * y, s * w * z, s * x * x, s * x * y, s * x * z
    yy, yz, zz = s * y * y, s * y * z, s * z * z
    return np.array([[1.0 - yy - zz, xy - wz, xz + wy],
                     [xy + wz, 1.0 - xx - zz, yz - wx],
                     [xz - wy, yz + wx, 1.0 - xx - yy]])
