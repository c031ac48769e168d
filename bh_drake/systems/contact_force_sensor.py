"""Per-finger contact force on the object, from the plant's contact results."""
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem

from ..contact_summary import SHAPE_CODES, contact_summary, summary_parts, summary_size

_OBJECT = -2            # the role of the object's geometries (fingers: 0-2, others: -1)
# No hydroelastic contact, no point pair, no contact at all (made once).
_NO_HYDRO = (np.zeros(0), np.zeros((0, 6)), np.zeros((0, 3)))
_NO_POINT_ROWS = np.zeros((0, 12))


class ContactForceSensor(LeafSystem):
    """What each finger applies to the object.

    @system
    name: ContactForceSensor
    input_ports:
    - contact_results   (the plant's ContactResults)
    - object_state      the object's free-body state [q_wxyz, p_WO, w_WO, v_WO], 13
    output_ports:
    - contact_summary   the six below in one (13 n + 6, ``parts``' order; the
                        station splits it in C++)
    - contact_forces    f_i (N), force finger i applies on the object, world frame, n x 3
    - contact_points    p_WC_i (m): force-weighted centroid of finger i's contacts, n x 3
    - contact_normals   n_i: unit push direction of finger i into the object (0 if no
                        contact), n x 3
    - normal_forces     f_i . n_i (N), n
    - contact_moments   m_i (N m), W frame, n x 3: the moment about p_WC_i of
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

    Geometries map to fingers by their body (``finger_bodies``: per finger,
    its links' names, Hand.finger_bodies; n fingers). The normal is the
    object's inward surface normal at the contact centroid, from its known
    shape and measured pose (box: the face the centroid lies on; sphere and
    cylinder: radial, or a cylinder's cap), so friction does not tilt it and a
    phalanx touching at an angle does not either (a normal taken from the
    finger's capsule axis was 22 deg off). A discrete plant reports the
    contacts of the last step's state (one step old).
    """

    def __init__(self, plant, object_body, shape: str, size, finger_bodies):
        super().__init__()
        if shape not in SHAPE_CODES:
            raise ValueError(f"shape={shape!r}: allowed {', '.join(SHAPE_CODES)}")
        size = np.asarray(size, float)
        self._shape_code = SHAPE_CODES[shape]
        self._half = size / 2 if shape != "cylinder" else \
            np.array([size[0], size[1] / 2])      # cylinder: (radius, half length)
        # geometry id's value -> _OBJECT or its finger's index (absent: neither, -1);
        # keyed by the int, which hashes cheaper than a GeometryId
        self._role = {g.get_value(): _OBJECT
                      for g in plant.GetCollisionGeometriesForBody(object_body)}
        for i, links in enumerate(finger_bodies):
            for link in links:
                for g in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(link)):
                    self._role[g.get_value()] = i
        self._n = len(finger_bodies)
        self.parts = summary_parts(self._n)       # the summary's (port, size), in its order
        self._no_contact = np.zeros(summary_size(self._n))
        self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorInputPort("object_state", 13)
        summary = self.DeclareVectorOutputPort(
            "contact_summary", self._no_contact.size, self._calc_summary,
            prerequisites_of_calc={self.all_input_ports_ticket()})
        self._summary = summary
        ends = np.cumsum([size for _, size in self.parts]).tolist()
        for (name, size), hi in zip(self.parts, ends):
            self.DeclareVectorOutputPort(
                name, size, self._slicer(hi - size, hi),
                prerequisites_of_calc={summary.cache_entry().ticket()})

    def _slicer(self, lo, hi):
        def calc(context, output):
            output.SetFromVector(self._summary.Eval(context)[lo:hi])
        return calc

    def get_input_port_contact_results(self):
        return self.get_input_port(0)

    def get_input_port_object_state(self):
        return self.get_input_port(1)

    def _contacts(self, results):
        """Per contact the object has: finger index (-1: not a finger), and
        the arrays contact_summary takes (hydroelastic: sign, F_Ac_W, centroid;
        point pairs: rows of 12). Few calls per contact: they are most of
        this system's step."""
        role = self._role
        fingers, signs, wrenches, points = [], [], [], []
        for k in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(k)
            surface = info.contact_surface()
            rM = role.get(surface.id_M().get_value(), -1)
            rN = role.get(surface.id_N().get_value(), -1)
            if rM == _OBJECT:
                signs.append(1.0)
                fingers.append(rN)
            elif rN == _OBJECT:
                signs.append(-1.0)
                fingers.append(rM)
            else:
                continue
            wrenches.append(info.F_Ac_W().get_coeffs())  # [moment; force] on M
            points.append(surface.centroid())
        hydro = (np.array(signs), np.array(wrenches), np.array(points)) if signs else _NO_HYDRO
        points_rows = []      # Python lists: a handful of pairs, numpy's calls cost more
        for k in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(k)
            pair = info.point_pair()
            rA, rB = role.get(pair.id_A.get_value(), -1), role.get(pair.id_B.get_value(), -1)
            if rB == _OBJECT:      # the force acts on B, the object; nhat_BA points out of it
                sign, finger = 1.0, rA
            elif rA == _OBJECT:
                sign, finger = -1.0, rB
            else:
                continue
            fingers.append(finger)
            points_rows.append([sign * v for v in info.contact_force().tolist()]
                               + info.contact_point().tolist() + [0.0, 0.0, 0.0]
                               + [-sign * v for v in pair.nhat_BA_W.tolist()])
        return fingers, hydro, (np.array(points_rows) if points_rows else _NO_POINT_ROWS)

    def _calc_summary(self, context, output: BasicVector):
        fingers, hydro, point_rows = self._contacts(self.get_input_port(0).Eval(context))
        if not fingers:
            output.SetFromVector(self._no_contact)
            return
        output.SetFromVector(contact_summary(
            np.array(fingers, dtype=np.int64), *hydro, point_rows,
            self.get_input_port(1).Eval(context), self._shape_code, self._half, self._n))
