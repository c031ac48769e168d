"""Per-finger contact force on the object, from the plant's contact results."""
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Capsule, Role, Sphere
from pydrake.multibody.plant import ContactResults
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, LeafSystem

from ..kinematics import FINGERS

SUMMARY_SIZE = 30    # forces (9), points (9), normals (9), normal forces (3)


class ContactForceSensor(LeafSystem):
    """What each finger applies to the object.

    @system
    name: ContactForceSensor
    input_ports:
    - contact_results   (the plant's ContactResults)
    - body_poses        (the plant's body poses, X_WB)
    output_ports:
    - contact_forces    f_i (N), force finger i applies on the object, world frame, 3 x 3
    - contact_points    p_WC_i (m): force-weighted centroid of finger i's contacts
    - contact_normals   n_i: unit push direction of finger i into the object (0 if no contact)
    - normal_forces     f_i . n_i (N), 3
    @endsystem

    Hydroelastic pairs: ``F_Ac_W`` acts on the body of geometry ``id_M`` at the
    contact surface's centroid. Point pairs (the fallback): ``contact_force()``
    acts on body B. Geometries map to fingers by their body's name prefix
    (f1_, f2_, f3_), through the SceneGraph inspector. The normal of a contact
    with a fingertip sphere runs from the sphere's centre to the contact
    centroid, with a phalanx capsule from its axis: the geometry of the rigid
    finger, so friction does not tilt it. A discrete plant reports the contacts
    of the last step's state (one step old).
    """

    def __init__(self, plant, scene_graph, object_body):
        super().__init__()
        inspector = scene_graph.model_inspector()
        self._object_geoms = set(plant.GetCollisionGeometriesForBody(object_body))
        self._geom = {}     # geometry id -> (finger index, body index, kind, data)
        for i, finger in enumerate(FINGERS):
            for link in ("proximal_link", "distal_link", "knuckle_link"):
                body = plant.GetBodyByName(f"{finger}_{link}")
                for g in plant.GetCollisionGeometriesForBody(body):
                    shape = inspector.GetShape(g)
                    X_BG = inspector.GetPoseInFrame(g)
                    if isinstance(shape, Sphere):
                        data = ("sphere", X_BG.translation().copy(), 0.0)
                    elif isinstance(shape, Capsule):
                        data = ("capsule", X_BG.translation().copy(),
                                X_BG.rotation().matrix()[:, 2] * shape.length() / 2)
                    else:
                        data = ("other", None, None)
                    self._geom[g] = (i, int(body.index()), *data)
        self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareAbstractInputPort("body_poses",
                                      AbstractValue.Make([RigidTransform()]))
        summary = self.DeclareVectorOutputPort(
            "contact_summary", SUMMARY_SIZE, self._calc_summary,
            prerequisites_of_calc={self.all_input_ports_ticket()})
        self._summary = summary
        for name, lo, hi in (("contact_forces", 0, 9), ("contact_points", 9, 18),
                             ("contact_normals", 18, 27), ("normal_forces", 27, 30)):
            self.DeclareVectorOutputPort(
                name, hi - lo, self._slicer(lo, hi),
                prerequisites_of_calc={summary.cache_entry().ticket()})

    def _slicer(self, lo, hi):
        def calc(context, output):
            output.SetFromVector(self._summary.Eval(context)[lo:hi])
        return calc

    def get_input_port_contact_results(self):
        return self.get_input_port(0)

    def get_input_port_body_poses(self):
        return self.get_input_port(1)

    def _normal(self, g, p_WC, X_WB_all, fallback):
        finger, body, kind, p_BG, half = self._geom[g]
        X_WB = X_WB_all[body]
        if kind == "sphere":
            d = p_WC - X_WB.multiply(p_BG)
        elif kind == "capsule":
            c = X_WB.multiply(p_BG)
            a = X_WB.rotation().multiply(half)
            t = np.clip(np.dot(p_WC - c, a) / np.dot(a, a), -1.0, 1.0)
            d = p_WC - (c + t * a)
        else:
            d = fallback
        norm = np.linalg.norm(d)
        return d / norm if norm > 1e-12 else np.zeros(3)

    def _calc_summary(self, context, output: BasicVector):
        results = self.get_input_port(0).Eval(context)
        X_WB_all = self.get_input_port(1).Eval(context)
        f = np.zeros((3, 3))
        pw = np.zeros((3, 3))
        nw = np.zeros((3, 3))
        wsum = np.zeros(3)
        contacts = []    # (finger geometry, force on object, point, fallback normal)
        for k in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(k)
            surface = info.contact_surface()
            gM, gN = surface.id_M(), surface.id_N()
            f_M = info.F_Ac_W().translational()
            if gM in self._object_geoms and gN in self._geom:
                contacts.append((gN, f_M, surface.centroid(), f_M))
            elif gN in self._object_geoms and gM in self._geom:
                contacts.append((gM, -f_M, surface.centroid(), -f_M))
        for k in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(k)
            pair = info.point_pair()
            gA, gB = pair.id_A, pair.id_B
            f_B = info.contact_force()
            if gB in self._object_geoms and gA in self._geom:
                contacts.append((gA, f_B, info.contact_point(), -pair.nhat_BA_W))
            elif gA in self._object_geoms and gB in self._geom:
                contacts.append((gB, -f_B, info.contact_point(), pair.nhat_BA_W))
        for g, f_obj, p_WC, fallback in contacts:
            i = self._geom[g][0]
            w = np.linalg.norm(f_obj)
            f[i] += f_obj
            pw[i] += w * p_WC
            nw[i] += w * self._normal(g, p_WC, X_WB_all, fallback)
            wsum[i] += w
        points = np.zeros((3, 3))
        normals = np.zeros((3, 3))
        fn = np.zeros(3)
        for i in range(3):
            if wsum[i] > 0:
                points[i] = pw[i] / wsum[i]
                n = np.linalg.norm(nw[i])
                normals[i] = nw[i] / n if n > 0 else 0.0
                fn[i] = f[i] @ normals[i]
        output.SetFromVector(np.concatenate([f.ravel(), points.ravel(),
                                             normals.ravel(), fn]))
