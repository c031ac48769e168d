"""The Allegro's grasp of an upright box: each tip on a side face, its links
clear of the box, solved on a plant of the hand and the box together.

The tips alone reach four side faces of a box in many poses, but in most of
them a finger's other links lie inside it: the middle, curled over the box to
its near face, did by 18 mm. So the touch is Drake's ``InverseKinematics``
(SNOPT) on the hand and a free box: each tip sphere touching its face
(BOX_FACES) within BOX_CENTRING of the face's horizontal centre and a tip
radius inside its top and bottom edges, the box upright with its base above
the pedestal's least height, every link (the tips aside) at least
BOX_CLEARANCE from it, the joints BOX_JOINT_MARGIN inside their limits (a
joint at its limit cannot press: the ring's abduction did not), near the
seed. Equal pushes on opposite faces balance; the moments of the pairs'
height differences are friction's (balanced_force_ratio).
"""
from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, CollisionFilterDeclaration, GeometrySet, ProximityProperties
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.solvers import SnoptSolver
from pydrake.systems.framework import DiagramBuilder

# The side face of an upright box each tip pushes on (its outward normal): the
# index and the ring, either side of the middle, across y; the middle, curled
# over the box, on its far face and the thumb, opposed to it, on its near one.
BOX_FACES = {"index": (0, 1, 0), "middle": (1, 0, 0), "ring": (0, -1, 0), "thumb": (-1, 0, 0)}
BOX_CENTRING = 0.002        # m, a tip's centre from its face's vertical midline
BOX_CLEARANCE = 0.001       # m, the least distance of a link (not a tip) from the box
BOX_JOINT_MARGIN = 0.05     # rad inside each joint's limits
# m, the box's pose is searched within these bounds of its centre in W (x, y;
# in front of the palm) and above the pedestal's least height (z).
BOX_REGION = ((0.0, -0.06), (0.15, 0.06))


class BoxScene:
    """A continuous plant of the hand and a free box of ``size`` (m), the tips'
    collisions with it filtered (they touch it), for the touch's IK and the
    approach's clearances (m, signed: negative inside)."""

    def __init__(self, hand, size):
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        self.hand_model = hand.add_to_plant(plant)
        self.box = plant.AddRigidBody("box", plant.AddModelInstance("box"), SpatialInertia(
            0.05, np.zeros(3), UnitInertia.SolidBox(*size)))
        box_geometry = plant.RegisterCollisionGeometry(self.box, RigidTransform(), Box(*size),
                                                       "box", ProximityProperties())
        plant.Finalize()
        tips = GeometrySet([g for f in hand.fingers() for g in plant.GetCollisionGeometriesForBody(
            plant.GetBodyByName(f.tip_body, self.hand_model))])
        scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration().ExcludeBetween(tips, GeometrySet(box_geometry)))
        self.diagram = builder.Build()
        self.plant, self.hand, self.size = plant, hand, np.asarray(size, float)
        self.context = plant.GetMyMutableContextFromRoot(self.diagram.CreateDefaultContext())
        self.joints = [plant.get_joint(j).position_start()
                       for j in plant.GetJointIndices(self.hand_model)
                       if plant.get_joint(j).num_positions() == 1]

    def set(self, q, c) -> None:
        self.plant.SetPositions(self.context, self.hand_model, q)
        self.plant.SetFreeBodyPose(self.context, self.box, RigidTransform(np.asarray(c, float)))

    def link_clearance(self, q, c) -> float:
        """The least signed distance of a link but the tips from the box."""
        self.set(q, c)
        query = self.plant.get_geometry_query_input_port().Eval(self.context)
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(0.05)
        return min((p.distance for p in pairs), default=0.05)

    def tip_clearance(self, q, c) -> float:
        """The least distance of a tip sphere from the box (negative: its
        centre inside)."""
        d = np.abs(self.hand.tip_centers(q) - np.asarray(c, float)) - self.size / 2
        outside = np.linalg.norm(np.maximum(d, 0.0), axis=1)
        inside = np.where(np.all(d < 0, axis=1), d.max(axis=1), 0.0)
        return float(np.min(outside + inside) - self.hand.fingers()[0].tip_radius)

    def touch(self, seed_q, rows, fingers, lowest: float):
        """(q, centre) of the four tips on their faces from the hand's pose
        ``seed_q`` (the box at the tips' centroid), or None if SNOPT finds none."""
        plant, hand = self.plant, self.hand
        ik = InverseKinematics(plant, self.context, with_joint_limits=False)
        frame, world, half = self.box.body_frame(), plant.world_frame(), self.size / 2
        ik.AddOrientationConstraint(world, RotationMatrix(), frame, RotationMatrix(), 0.0)
        (x_lo, y_lo), (x_hi, y_hi) = BOX_REGION
        ik.AddPositionConstraint(frame, np.zeros(3), world, [x_lo, y_lo, lowest],
                                 [x_hi, y_hi, lowest + 0.2])
        tip = hand.fingers()[0].tip_radius
        for row, name in zip(rows, fingers):
            lo, hi = _face_box(np.asarray(BOX_FACES[name], float), half, tip)
            f = hand.fingers()[row]
            ik.AddPositionConstraint(plant.GetBodyByName(f.tip_body, self.hand_model).body_frame(),
                                     f.p_BT, frame, lo, hi)
        ik.AddMinimumDistanceLowerBoundConstraint(BOX_CLEARANCE, 0.01)
        prog, q = ik.get_mutable_prog(), ik.q()
        limits = hand.joint_limits()
        qh = np.clip(seed_q, limits[:, 0] + BOX_JOINT_MARGIN, limits[:, 1] - BOX_JOINT_MARGIN)
        prog.AddBoundingBoxConstraint(limits[:, 0] + BOX_JOINT_MARGIN,
                                      limits[:, 1] - BOX_JOINT_MARGIN, q[self.joints])
        prog.AddQuadraticErrorCost(np.eye(len(qh)), qh, q[self.joints])
        self.set(qh, hand.tip_centers(qh)[rows].mean(axis=0))
        result = SnoptSolver().Solve(prog, plant.GetPositions(self.context))
        if not result.is_success():
            return None
        plant.SetPositions(self.context, result.GetSolution(q))
        return (plant.GetPositions(self.context, self.hand_model),
                plant.GetFreeBodyPose(self.context, self.box).translation())


def _face_box(n, half, tip):
    """Bounds (box frame, m) of a tip's centre on the face of outward normal n:
    a tip radius out of its plane, within BOX_CENTRING of its vertical
    midline, a tip radius inside its top and bottom edges."""
    axis = int(np.argmax(np.abs(n)))
    lo, hi = -half + tip, half - tip
    lo[axis] = hi[axis] = n[axis] * (half[axis] + tip)
    along = 1 - axis            # the face's horizontal direction (x or y)
    lo[along], hi[along] = -BOX_CENTRING, BOX_CENTRING
    return lo, hi
