"""The grasp's statics and kinematics for n point contacts, any hand (pure
numpy and numba): the grasp matrix G (eq. 1-2), the contact map (eq. 3-4),
the internal forces (eq. 35's F_I) and the object twists a hand's contact
Jacobian can produce (eq. 5: G^T V in the range of J_h). Frames: W (palm);
twists V = [v_WO; w_WO] at the object's COM; forces in N, lengths in m. The
paper's hand's closed-form contact Jacobians are bh_drake/hands/paper/contacts.py.
"""
import numpy as np
from numba import njit


def cross(a, b) -> np.ndarray:
    """a x b of 3-vectors, or row by row of (N, 3) arrays (numpy's cross costs
    ~30x more on a few vectors)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape == (3,) and b.shape == (3,):
        (a0, a1, a2), (b0, b1, b2) = a.tolist(), b.tolist()
        return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def skew(r) -> np.ndarray:
    """[r x]: the (3, 3) skew-symmetric matrix with skew(r) @ f = r x f."""
    x, y, z = np.asarray(r, dtype=float).reshape(3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def grasp_matrix(p_contacts, p_object) -> np.ndarray:
    """Grasp matrix G (6, 3n) of eq. 1-2, G = [G_1 ... G_n],
    G_i = [I3; [r_ci x]], r_ci = p_contact_i - p_object (m, world frame).

    p_contacts: (n, 3) contact points p_WCi; p_object: (3,) the object's COM
    p_WO (the point the wrench is taken about).

    Statics: the contact forces f_c = [f_1; ...; f_n] (N, world frame, applied
    by the fingers on the object) give the object wrench about its COM
    [F; tau] = G f_c (N; N m), with F = sum f_i and tau = sum r_ci x f_i.
    Kinematics (duality): for the rigid object moving with COM velocity v_o and
    angular velocity w_o (world frame), the contact-point velocities are
    v_c = G^T [v_o; w_o], since v_ci = v_o + [r_ci x]^T w_o = v_o + w_o x r_ci.
    """
    P = np.atleast_2d(np.asarray(p_contacts, dtype=float))
    if P.shape[1] != 3:
        raise ValueError(f"p_contacts must be (n, 3), got {P.shape}")
    return _grasp_matrix(P, np.asarray(p_object, dtype=float).reshape(3))


@njit(cache=True)
def _grasp_matrix(P, p_o):
    G = np.zeros((6, 3 * P.shape[0]))
    for i in range(P.shape[0]):
        x, y, z = P[i, 0] - p_o[0], P[i, 1] - p_o[1], P[i, 2] - p_o[2]
        for j in range(3):
            G[j, 3 * i + j] = 1.0
        G[3, 3 * i + 1], G[3, 3 * i + 2] = -z, y
        G[4, 3 * i], G[4, 3 * i + 2] = z, -x
        G[5, 3 * i], G[5, 3 * i + 1] = -y, x
    return G


def contact_map_A(r_f) -> np.ndarray:
    """A_i = [I3; [r_f x]] (6, 3) of eq. 3-4: maps a force f (N, world frame)
    applied at a point offset r_f (m) from the reference point to the
    equivalent wrench [f; r_f x f] about that reference point. (G_i of eq. 1-2
    is A_i with r_f = r_ci.)"""
    return np.vstack([np.eye(3), skew(r_f)])


def in_subspace_residual(analysis, twist) -> float:
    """|twist - its projection on ``analysis.manipulable`` (6 x k, orthonormal)| / |twist|."""
    V = np.asarray(twist, float)
    B = analysis.manipulable
    return float(np.linalg.norm(V - B @ (B.T @ V)) / max(np.linalg.norm(V), 1e-15))


def null_rank(sv, tol: float = 1e-9) -> int:
    """The rank of a grasp matrix (6 x 3n) from its singular values ``sv``:
    6 unless some are below tol x the largest (two contacts, or three in a
    line, leave the twist about their line free)."""
    return int(min(6, np.sum(np.asarray(sv) > tol * max(float(np.max(sv)), 1.0))))


def internal_forces(G, normals, magnitudes) -> np.ndarray:
    """Contact forces (3n,) of n contacts that exert no net wrench (G f = 0 exactly) and whose
    normal components are as close as they can be to ``magnitudes`` (N): eq.
    35's F_I, keeping each finger at its desired normal force. f = Z c with Z
    a basis of null(G) and c the least-squares (minimum-norm) fit of the
    normals. When the normals can be met (the pinch, 120 deg radial grips)
    they are; when they cannot (two_against_one with F1 + F2 != F3), the
    balanced pattern nearest to them is taken rather than one that pushes
    the object. The tangential parts are the friction the grasp must supply
    (for the box pinch, F3's push shared by F1 and F2)."""
    # numpy here, and a compiled twin for the control loop (_internal_forces): the
    # grasp plan and the grip's force basis are made of these, and an ulp of
    # difference in them moved the paper's IMC grasp (imc_surface, a stick-slip
    # case) by 6% in drift; numpy's LAPACK keeps the plan's bits.
    G = np.asarray(G, float)
    _, sv, Vt = np.linalg.svd(G)
    Z = Vt[null_rank(sv):].T                           # (3n, 3n - rank G): null(G)
    n = G.shape[1] // 3
    N = np.zeros((n, 3 * n))
    for i in range(n):
        N[i, 3 * i:3 * i + 3] = normals[i]
    c = np.linalg.lstsq(N @ Z, np.asarray(magnitudes, float), rcond=1e-3)[0]
    return Z @ c


@njit(cache=True)
def _internal_forces(G, normals, magnitudes):
    """internal_forces, compiled (the object law's, every step)."""
    _, sv, Vt = np.linalg.svd(G)
    rank = 0
    for s in sv:
        if s > 1e-9 * max(sv[0], 1.0):
            rank += 1
    Z = np.ascontiguousarray(Vt[min(rank, 6):].T)      # (3n, 3n - rank G): null(G)
    n = G.shape[1] // 3
    N = np.zeros((n, 3 * n))
    for i in range(n):
        N[i, 3 * i:3 * i + 3] = normals[i]
    # A squeeze along a line tangential to both its contacts' normals (F1-F2 in
    # two_against_one) has no normal component: its singular value is rounding
    # noise (~1e-16, the others >= 0.5 in every planned grasp). lstsq's default
    # cutoff kept it on some steps and returned 6e15 N; drop it explicitly.
    c = np.linalg.lstsq(N @ Z, magnitudes, rcond=1e-3)[0]
    return Z @ c


def coupled_manipulable_subspace(G, JT, tol: float = 1e-8):
    """The object twists V (6, [v_WO; w_WO] at the COM) that actuators moving the
    contacts as JT (9 x m) can produce without breaking hard-finger contact:
    G^T V in range(JT). Returns (basis (6 x k), blocked (6 x (6-k))), both
    orthonormal; k is the subspace's dimension. With JT = J_h it is
    analyze_grasp's subspace; a hand with motors passes J_h T of its motors."""
    G, JT = np.asarray(G, float), np.asarray(JT, float)
    P_perp = np.eye(JT.shape[0]) - JT @ np.linalg.pinv(JT)
    _, sv, Vt = np.linalg.svd(P_perp @ G.T)
    order = np.argsort(sv)
    sv, Vt = sv[order], Vt[order]
    k = int(np.sum(sv < tol * max(1.0, np.linalg.norm(G))))
    return Vt[:k].T, Vt[k:].T
