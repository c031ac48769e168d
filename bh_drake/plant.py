"""Plant builders: the simulated hand (+ object) and the controllers' own model.

Frames: W is the world; the palm frame P coincides with W (palm welded
palm-up, its normal along +z_W, palm top at z = the hand's ``palm_top``). Units: SI.
"""
from __future__ import annotations

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    CollisionFilterDeclaration,
    Cylinder,
    GeometrySet,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    PrismaticJoint,
    SpatialInertia,
    UnitInertia,
)

from .config import Config, ObjectConfig
from .scenario import Scenario
from .grasp_planning import (
    effective_normal_stiffness,
    object_size,
    pressure_depth,
)

def make_controller_plant(scenario: Scenario | Config) -> MultibodyPlant:
    """The controllers' model: the hand alone, masses scaled by uncertainty.mass_scale.

    Continuous (no contact, no SceneGraph): controllers only evaluate M, C, G.
    """
    sc = Scenario.of(scenario)
    plant = MultibodyPlant(0.0)
    sc.hand.add_to_plant(plant, sc.cfg.uncertainty.mass_scale)
    plant.Finalize()
    return plant


def add_plant(builder, scenario: Scenario | Config, object_pose=None, fixture=None):
    """The simulated plant (discrete, ``cfg.plant``: SAP, hydroelastic) in
    ``builder``: the hand (with its constraints, bh_drake.hands), and with ``object_pose`` = (size, p_WO, pedestal height or
    None) the object (and its pedestal); with ``fixture`` = (size, X_WF) a
    ``cfg.object`` welded to the world at X_WF. Returns (plant, scene_graph,
    hand, object body or None), the plant finalized."""
    sc = Scenario.of(scenario)
    cfg, model = sc.cfg, sc.hand
    plant, scene_graph = AddMultibodyPlant(cfg.plant, builder)
    friction = cfg.object.friction if object_pose is not None else None
    size = object_pose[0] if object_pose is not None else None
    # Under point contact only (hydroelastic's fallback contacts keep Drake's
    # defaults); fingers 1000x stiffer than the object leave it 99.9% in series.
    point = cfg.plant.contact_model == "point" and object_pose is not None
    k_object = point_stiffness(cfg, size, float(model.tip_radii().min())) if point else None
    hand = model.add_to_plant(plant, 1.0, friction, cfg.hand.finger_resolution_hint,
                              None if k_object is None else 1e3 * k_object)
    model.add_constraints(plant, hand)
    body = None
    if object_pose is not None:
        size, p_WO, pedestal = object_pose
        body = add_object(plant, cfg.object, size, p_WO, k_object)
        if pedestal is not None:
            add_pedestal(plant, scene_graph, p_WO, pedestal,
                         plant.GetBodyByName(model.base_link, hand), model.palm_top)
    if fixture is not None:
        add_fixture(plant, cfg.object, *fixture)
    plant.Finalize()
    return plant, scene_graph, hand, body


def object_inertia(o: ObjectConfig, size=None) -> SpatialInertia:
    """Solid, uniform-density inertia about the object's COM (kg, kg m^2)."""
    size = object_size(o.shape, o.size if size is None else size)
    if o.shape == "box":
        unit = UnitInertia.SolidBox(*size)
    elif o.shape == "sphere":
        unit = UnitInertia.SolidSphere(size[0])
    else:
        unit = UnitInertia.SolidCylinder(size[0], size[1], [0, 0, 1])
    return SpatialInertia(o.mass, np.zeros(3), unit)


def object_shape(shape: str, size):
    if shape == "box":
        return Box(*size)
    if shape == "sphere":
        return Sphere(size[0])
    return Cylinder(size[0], size[1])


def point_stiffness(cfg: Config, size, tip_radius: float) -> float:
    """The object's point-contact stiffness (N/m, used when plant.contact_model
    is point): the hydroelastic tip contact's dF/d(delta) at F_d, so that both
    contact models are equally stiff where the grasp regulates the force
    (``tip_radius``: the hand's smallest tip's, m)."""
    o = cfg.object
    return effective_normal_stiffness(o.hydroelastic_modulus, pressure_depth(o.shape, size),
                                      cfg.grasp.desired_force, tip_radius)


def add_object(plant: MultibodyPlant, o: ObjectConfig, size, p_WO,
               point_stiffness: float | None = None):
    """A free, compliant-hydroelastic object with its centre at ``p_WO`` (m, W),
    axes along W's. The object carries the contact compliance (its modulus is
    the known stiffness of the paper's compliance model); fingers are rigid.
    ``point_stiffness`` (N/m) is its stiffness under point contact."""
    model = plant.AddModelInstance("object")
    body = plant.AddRigidBody("object", model, object_inertia(o, size))
    _register_object_geometry(plant, body, o, size, point_stiffness)
    plant.SetDefaultFloatingBaseBodyPose(body, RigidTransform(np.asarray(p_WO, float)))
    return body


def add_fixture(plant: MultibodyPlant, o: ObjectConfig, size, X_WF: RigidTransform):
    """The object of ``o`` (its shape, contact material) welded to the world at
    X_WF: something the fingers can close on that does not move (the breakaway
    demonstration's cylinder)."""
    model = plant.AddModelInstance("fixture")
    body = plant.AddRigidBody("fixture", model, object_inertia(o, size))
    _register_object_geometry(plant, body, o, size)
    plant.WeldFrames(plant.world_frame(), body.body_frame(), X_WF)
    return body


def _register_object_geometry(plant: MultibodyPlant, body, o: ObjectConfig, size,
                              k_point: float | None = None) -> None:
    """o's compliant-hydroelastic collision geometry (point-contact stiffness
    ``k_point`` N/m if given) and its visual, on ``body``."""
    props = ProximityProperties()
    AddContactMaterial(dissipation=o.hunt_crossley_dissipation,
                       friction=CoulombFriction(o.friction, o.friction),
                       properties=props)
    props.AddProperty("material", "relaxation_time", o.relaxation_time)
    if k_point is not None:
        props.AddProperty("material", "point_contact_stiffness", k_point)
    AddCompliantHydroelasticProperties(resolution_hint=o.resolution_hint,
                                       hydroelastic_modulus=o.hydroelastic_modulus,
                                       properties=props)
    shape = object_shape(o.shape, size)
    plant.RegisterCollisionGeometry(body, RigidTransform(), shape, "object_collision", props)
    plant.RegisterVisualGeometry(body, RigidTransform(), shape, "object_visual",
                                 np.array([0.9, 0.7, 0.2, 1.0]))


# The pedestal's drive: a PD-controlled actuator on its prismatic joint (SAP
# integrates it implicitly). 2e4 N/m holds a 0.3 kg object within 0.15 mm;
# 300 N s/m damps the 0.05 kg post near critically with it on top.
PEDESTAL_MASS = 0.05            # kg
PEDESTAL_GAINS = (2e4, 300.0)   # N/m, N s/m
PEDESTAL_FORCE_LIMIT = 50.0     # N


def add_pedestal(plant: MultibodyPlant, scene_graph, p_WO, height: float, palm,
                 palm_top: float):
    """A thin rigid post from ``palm_top`` (z in W, m: the hand's) up
    ``height`` (m) under the object at p_WO, on a vertical prismatic joint
    (``pedestal_lift``: 0 raised, negative lowered, m) whose PD-controlled actuator follows the plant's desired-state
    input of model instance ``pedestal``: the support can be withdrawn. Its
    collisions with ``palm`` (the hand's base body) are filtered (it sinks
    into the palm when lowered). Returns the model instance."""
    model = plant.AddModelInstance("pedestal")
    body = plant.AddRigidBody("pedestal", model, SpatialInertia.SolidBoxWithMass(
        PEDESTAL_MASS, 0.02, 0.02, height))
    base = plant.AddFrame(FixedOffsetFrame(
        "pedestal_base", plant.world_frame(),
        RigidTransform([p_WO[0], p_WO[1], palm_top + height / 2]), model))
    joint = plant.AddJoint(PrismaticJoint("pedestal_lift", base, body.body_frame(),
                                          [0.0, 0.0, 1.0]))
    actuator = plant.AddJointActuator("pedestal_drive", joint, PEDESTAL_FORCE_LIMIT)
    actuator.set_controller_gains(PdControllerGains(p=PEDESTAL_GAINS[0], d=PEDESTAL_GAINS[1]))
    props = ProximityProperties()
    AddContactMaterial(friction=CoulombFriction(0.5, 0.5), properties=props)
    AddRigidHydroelasticProperties(properties=props)
    shape = Box(0.02, 0.02, height)
    geometry = plant.RegisterCollisionGeometry(body, RigidTransform(), shape,
                                               "pedestal_collision", props)
    plant.RegisterVisualGeometry(body, RigidTransform(), shape, "pedestal_visual",
                                 np.array([0.5, 0.5, 0.5, 1.0]))
    scene_graph.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeBetween(
        GeometrySet(plant.GetCollisionGeometriesForBody(palm)), GeometrySet([geometry])))
    return model
