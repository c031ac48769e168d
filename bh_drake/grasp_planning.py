"""A grasp plan and the contact's stiffness, for any hand (pure numpy).

``GraspPlan`` is what a hand's planner (``Hand.plan_grasp``) returns: where
its n fingers touch the object and push, its poses and the balanced grip's
normal-force ratio. Frames: W = the palm frame (z along the palm normal). n_i
is the *push direction* of finger i: the unit inward normal of the object's
surface at the contact, along which the finger's force is regulated. The
stiffness functions give a rigid sphere tip (radius R, m) pressed into the
object's compliant hydroelastic field (modulus E, Pa; pressure depth h, m).
``GEOMETRIES`` names the grasp geometries of ``grasp.geometry`` by shape (the
paper's hand's planner, bh_drake/hands/paper/planner.py, describes each).
"""
from dataclasses import dataclass, field

import numpy as np

from .grasp_analysis import grasp_matrix, internal_forces

DEFAULT_SIZES = {"box": [0.07, 0.04, 0.04], "sphere": [0.035], "cylinder": [0.035, 0.06]}
GEOMETRIES = {"box": ("two_against_one", "pinch"), "sphere": ("radial",),
              "cylinder": ("radial",)}


@dataclass
class GraspPlan:
    p_WO: np.ndarray           # (3,) object centre at rest on the pedestal, m
    p_WC: np.ndarray           # (n, 3) nominal contact points on the surface, one row a finger
    n_W: np.ndarray            # (n, 3) push directions (unit, into the object)
    p_WT_touch: np.ndarray     # (n, 3) tip-sphere centres when just touching
    p_WT_pre: np.ndarray       # (n, 3) tip-sphere centres at the pre-grasp
    q_pregrasp: np.ndarray     # (nq,) joint angles of the pre-grasp, rad
    q_touch: np.ndarray        # (nq,) joint angles when just touching, rad
    pressure_depth: float      # m, depth over which the object's pressure rises to E
    geometry: str              # one of GEOMETRIES[shape]
    force_ratio: np.ndarray    # (n,) normal-force targets / the smallest one (G f = 0)
    friction_needed: float     # largest |tangential| / normal force of the balanced grip
    # (k, nq) joint poses the approach passes through, at rest, from the hand's home
    # to q_pregrasp (none: straight there in joint space), rad
    approach_via: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    def approach(self, home) -> list:
        """The approach's joint poses (rad), from ``home`` through approach_via
        to q_pregrasp (trajectories.quintic_through runs through them)."""
        return [np.asarray(home, float), *self.approach_via, self.q_pregrasp]


def object_size(shape: str, size, defaults=None) -> tuple:
    """The object's dimensions (m): ``size`` as given, or if empty the shape's
    of ``defaults`` ({shape: size}: the hand's, Hand.object_sizes; DEFAULT_SIZES
    if None)."""
    return tuple(float(x) for x in (size if len(size) else
                                    (DEFAULT_SIZES if defaults is None else defaults)[shape]))


def object_half_height(shape: str, size) -> float:
    if shape == "box":
        return size[2] / 2
    return size[0] if shape == "sphere" else size[1] / 2


def pressure_depth(shape: str, size) -> float:
    """Drake's compliant pressure fields grow linearly from 0 on the surface to E
    at this depth: half the smallest box edge, the sphere radius, the cylinder's
    smaller of radius and half-length."""
    if shape == "box":
        return min(size) / 2
    if shape == "sphere":
        return size[0]
    return min(size[0], size[1] / 2)


def balanced_force_ratio(p_WC, p_WO, n_W, tol: float = 1e-9):
    """(ratio (n,), friction needed): normal-force magnitudes m (smallest 1)
    with G N m = 0, pushes only, if the contacts admit them (of several such
    patterns, two opposed pairs say, the one nearest equal magnitudes);
    otherwise equal magnitudes and the friction the internal-force solve then
    needs."""
    G = grasp_matrix(p_WC, p_WO)
    n = len(n_W)
    GN = np.column_stack([G[:, 3 * i:3 * i + 3] @ n_W[i] for i in range(n)])
    _, sv, Vt = np.linalg.svd(GN, full_matrices=True)
    m = Vt[-1] * np.sign(Vt[-1].sum())
    null = Vt[int(np.sum(sv >= tol * max(sv[0], 1.0))):]
    if len(null) > 1:
        m = null.T @ (null @ np.ones(n))
    if sv[-1] < tol * max(sv[0], 1.0) and np.all(m > tol):
        ratio = m / m.min()
    else:
        ratio = np.ones(n)
    f = internal_forces(G, n_W, ratio).reshape(n, 3)
    t = f - (np.sum(f * n_W, axis=1) / 1.0)[:, None] * n_W
    return ratio, float(np.max(np.linalg.norm(t, axis=1) / ratio))


def effective_normal_stiffness(modulus: float, depth: float, force, tip_radius):
    """Normal stiffness dF/d(delta) (N/m) of a rigid sphere tip pressed with
    ``force`` into a compliant hydroelastic body (modulus E, pressure depth h).

    Pressure p = E d / h on the penetrated cap (d = depth below the surface);
    for delta << tip radius the cap is a disc of radius^2 = 2 R delta, so
    F = pi R E delta^2 / h and k = dF/d delta = 2 sqrt(pi R E F / h).
    The stiffness grows with the force: evaluate it at F_d.
    """
    return 2.0 * np.sqrt(np.pi * tip_radius * modulus * force / depth)


def contact_force_coefficient(modulus: float, depth: float, tip_radius):
    """c (N/m^2) of F = c delta^2, the tip's normal force at penetration delta."""
    return np.pi * tip_radius * modulus / depth


def penetration_at(modulus: float, depth: float, force, tip_radius):
    """delta (m) at which the tip's normal force is ``force`` (inverse of F(delta))."""
    return np.sqrt(force * depth / (np.pi * tip_radius * modulus))
