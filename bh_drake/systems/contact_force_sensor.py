"""Per-finger contact force on the object, from the plant's contact results."""
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem

from ..kinematics import FINGERS
from ..object_kinematics import quaternion_to_rotation

# forces (9), points (9), normals (9), normal forces (3), moments (9), external wrench (6)
SUMMARY_SIZE = 45


def _sign(x: float) -> float:
    return (x > 0) - (x < 0)


class ContactForceSensor(LeafSystem):
    """What each finger applies to the object.

    @system
    name: ContactForceSensor
    input_ports:
    - contact_results   (the plant's ContactResults)
    - object_state      the object's free-body state [q_wxyz, p_WO, w_WO, v_WO], 13
    output_ports:
    - contact_forces    f_i (N), force finger i applies on the object, world frame, 3 x 3
    - contact_points    p_WC_i (m): force-weighted centroid of finger i's contacts
    - contact_normals   n_i: unit push direction of finger i into the object (0 if no contact)
    - normal_forces     f_i . n_i (N), 3
    - contact_moments   m_i (N m), W frame, 3 x 3: the moment about p_WC_i of
                        everything finger i applies to the object
    - external_wrench   [f; M] (N; N m), W frame, 6: the net wrench on the object
                        of every contact that is not a finger's (the pedestal),
                        the moment about the object's origin p_WO (its COM)
    @endsystem

    Hydroelastic pairs: ``F_Ac_W`` acts on the body of geometry ``id_M`` at the
    contact surface's centroid C, as a force *and* a moment about C (the
    patch's pressure and friction are not a single force through C). Point
    pairs (the fallback): ``contact_force()`` acts on body B at the contact
    point, with no moment.

    Finger i's contact wrench on the object is reported whole: the force f_i
    acting at p_WC_i plus the moment m_i, i.e. about the object's COM

        w_i = [f_i; (p_WC_i - p_WO) x f_i + m_i],
        m_i = sum_k (p_WCk - p_WC_i) x f_k + M_Ck   (k: finger i's patches).

    A fingertip touches with two overlapping patches (the tip sphere and the
    distal capsule's end), and a patch carries friction couples (torsion,
    rolling resistance), so m_i is not zero: in the exact-model manipulate run
    |m_i| was 8-13 mN m (median; up to 33) and |sum_i m_i| 15 mN m, against
    the ~1.7 mN m of moment the object controller commands
    (REPORT_object.md). The pedestal's reaction (up to 4.4 N while the grip
    still presses the object onto it at the hand-over) is ``external_wrench``.

    Geometries map to fingers by their body's name prefix
    (f1_, f2_, f3_). The normal is the
    object's inward surface normal at the contact centroid, from its known
    shape and measured pose (box: the face the centroid lies on; sphere and
    cylinder: radial, or a cylinder's cap), so friction does not tilt it and a
    phalanx touching at an angle does not either (a normal taken from the
    finger's capsule axis was 22 deg off). A discrete plant reports the
    contacts of the last step's state (one step old).
    """

    def __init__(self, plant, object_body, shape: str, size):
        super().__init__()
        self._shape, self._size = shape, np.asarray(size, float)
        self._half = (self._size / 2).tolist() if shape != "cylinder" else \
            [self._size[0], self._size[1] / 2]   # cylinder: (radius, half length)
        self._object_geoms = set(plant.GetCollisionGeometriesForBody(object_body))
        self._geom = {}     # geometry id -> (finger index, finger, link)
        for i, finger in enumerate(FINGERS):
            for link in ("proximal", "distal", "knuckle"):
                body = plant.GetBodyByName(f"{finger}_{link}_link")
                for g in plant.GetCollisionGeometriesForBody(body):
                    self._geom[g] = (i, finger, link)
        self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorInputPort("object_state", 13)
        summary = self.DeclareVectorOutputPort(
            "contact_summary", SUMMARY_SIZE, self._calc_summary,
            prerequisites_of_calc={self.all_input_ports_ticket()})
        self._summary = summary
        for name, lo, hi in (("contact_forces", 0, 9), ("contact_points", 9, 18),
                             ("contact_normals", 18, 27), ("normal_forces", 27, 30),
                             ("contact_moments", 30, 39), ("external_wrench", 39, 45)):
            self.DeclareVectorOutputPort(
                name, hi - lo, self._slicer(lo, hi),
                prerequisites_of_calc={summary.cache_entry().ticket()})

    def _slicer(self, lo, hi):
        def calc(context, output):
            output.SetFromVector(self._summary.Eval(context)[lo:hi])
        return calc

    def get_input_port_contact_results(self):
        return self.get_input_port(0)

    def get_input_port_object_state(self):
        return self.get_input_port(1)

    def _normal(self, R, p_WO, P, fallback):
        """Inward unit normal (W, a 3-tuple) of the object's surface nearest the
        centroid P; ``fallback`` where that is undefined. R: R_WO as nested
        lists. Scalar arithmetic: a step has a handful of contacts, and
        numpy's per-call cost dominates on arrays that small."""
        d = [P[k] - p_WO[k] for k in range(3)]
        p = [R[0][j] * d[0] + R[1][j] * d[1] + R[2][j] * d[2] for j in range(3)]  # O frame
        n_O = [0.0, 0.0, 0.0]
        if self._shape == "box":
            ratios = [abs(p[j]) / self._half[j] for j in range(3)]
            k = ratios.index(max(ratios))
            n_O[k] = -_sign(p[k])
        elif self._shape == "sphere":
            n_O = [-p[0], -p[1], -p[2]]
        elif math.hypot(p[0], p[1]) / self._half[0] >= abs(p[2]) / self._half[1]:
            n_O = [-p[0], -p[1], 0.0]              # the cylinder's side
        else:
            n_O[2] = -_sign(p[2])                  # a cap
        n = [R[i][0] * n_O[0] + R[i][1] * n_O[1] + R[i][2] * n_O[2] for i in range(3)]
        norm = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
        if norm < 1e-12:
            n, norm = list(fallback), math.sqrt(sum(v * v for v in fallback))
        return [v / norm for v in n] if norm > 1e-12 else [0.0, 0.0, 0.0]

    def _contacts(self, results):
        """(finger index or -1, force on the object, point, moment about it,
        fallback normal) of every contact the object has."""
        out = []
        for k in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(k)
            surface = info.contact_surface()
            gM, gN = surface.id_M(), surface.id_N()
            if gM in self._object_geoms:
                sign, finger = 1.0, self._finger(gN)
            elif gN in self._object_geoms:
                sign, finger = -1.0, self._finger(gM)
            else:
                continue
            F = sign * info.F_Ac_W().get_coeffs()       # [moment; force] on M
            out.append((finger, F[3:], surface.centroid(), F[:3], F[3:]))
        for k in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(k)
            pair = info.point_pair()
            f_B = info.contact_force()
            if pair.id_B in self._object_geoms:
                out.append((self._finger(pair.id_A), f_B, info.contact_point(), np.zeros(3),
                            -pair.nhat_BA_W))
            elif pair.id_A in self._object_geoms:
                out.append((self._finger(pair.id_B), -f_B, info.contact_point(), np.zeros(3),
                            pair.nhat_BA_W))
        return out

    def _finger(self, geometry) -> int:
        g = self._geom.get(geometry)
        return -1 if g is None else g[0]

    def _calc_summary(self, context, output: BasicVector):
        contacts = self._contacts(self.get_input_port(0).Eval(context))
        summary = np.zeros(SUMMARY_SIZE)
        if contacts:
            x = self.get_input_port(1).Eval(context)
            summary[:] = self._summarize(contacts, quaternion_to_rotation(x[:4]), x[4:7])
        output.SetFromVector(summary)

    def _summarize(self, contacts, R_WO, p_WO) -> np.ndarray:
        """Per finger: force, force-weighted centroid, normal, normal force and
        moment about the centroid; the non-finger contacts' wrench about p_WO."""
        R, p_o = R_WO.tolist(), p_WO.tolist()
        # Per finger (rows 0-2) and the rest (row 3): force, w p, w n, moment
        # about p_o, with w = |force|.
        f, pw, nw, mom = ([[0.0] * 3 for _ in range(4)] for _ in range(4))
        wsum = [0.0] * 3
        for i, F, P, M, fallback in contacts:
            F, P, M = F.tolist(), P.tolist(), M.tolist()
            r = [P[0] - p_o[0], P[1] - p_o[1], P[2] - p_o[2]]
            _add(f[i], F)
            _add(mom[i], [a + b for a, b in zip(_cross(r, F), M)])
            if i < 0:
                continue
            w = math.sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2])
            wsum[i] += w
            _add(pw[i], [w * v for v in P])
            _add(nw[i], [w * v for v in self._normal(R, p_o, P, fallback.tolist())])
        out = np.zeros(SUMMARY_SIZE)
        out[39:] = f[3] + mom[3]                    # row 3 is index -1: not a finger
        for i in range(3):
            if wsum[i] > 0:
                out[_FIELDS[:, i]] = _finger_summary(f[i], pw[i], nw[i], mom[i], wsum[i], p_o)
        return out


# Where finger i's values sit in the summary: force, point, normal, normal
# force, moment (13 entries).
_FIELDS = np.array([[*range(3 * i, 3 * i + 3), *range(9 + 3 * i, 12 + 3 * i),
                     *range(18 + 3 * i, 21 + 3 * i), 27 + i, *range(30 + 3 * i, 33 + 3 * i)]
                    for i in range(3)]).T


def _cross(a, b) -> list:
    """a x b of two 3-sequences of floats, as a list."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _add(acc, v):
    acc[0] += v[0]
    acc[1] += v[1]
    acc[2] += v[2]


def _finger_summary(f, pw, nw, m_O, wsum, p_o):
    """One held finger's force, centroid, unit normal, normal force and its
    moment about the centroid (from the moment about p_o), as 13 floats."""
    pt = [v / wsum for v in pw]
    norm = math.sqrt(nw[0] * nw[0] + nw[1] * nw[1] + nw[2] * nw[2])
    n = [v / norm for v in nw] if norm > 0 else [0.0, 0.0, 0.0]
    r = [pt[0] - p_o[0], pt[1] - p_o[1], pt[2] - p_o[2]]
    m = [a - b for a, b in zip(m_O, _cross(r, f))]
    return f + pt + n + [f[0] * n[0] + f[1] * n[1] + f[2] * n[2]] + m
