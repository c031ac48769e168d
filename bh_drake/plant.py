"""Plant builders: the simulated hand (+ object) and the controllers' own model.

Frames: W is the world; the palm frame P coincides with W (palm welded
palm-up, its normal along +z_W, palm top at z = 0.05 m). Units: SI.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import (AddCompliantHydroelasticProperties,
                              AddContactMaterial, AddRigidHydroelasticProperties,
                              Box, Cylinder, ProximityProperties, Sphere)
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (AddMultibodyPlant, CoulombFriction,
                                     MultibodyPlant, MultibodyPlantConfig)
from pydrake.multibody.tree import SpatialInertia, UnitInertia

from .config import Config, ObjectConfig
from .grasp_planning import object_half_height
from .kinematics import JOINT_NAMES

MODEL_PATH = Path(__file__).resolve().parent.parent / "models" / "barrett.sdf"
SDF_NS = "{http://drake.mit.edu}"
PALM_TOP_Z = 0.05      # m, base height h of the paper

# Barrett's published BH8-280 masses (kg), by link-name suffix.
BH8_280_MASSES = {"knuckle_link": 0.141, "proximal_link": 0.062,
                  "distal_link": 0.042, "palm": 0.61}


def hand_sdf_text(mass_scale: float = 1.0, hand_model: str = "paper",
                  friction: float | None = None,
                  resolution_hint: float | None = None) -> str:
    """The hand SDF with masses replaced or scaled, and the fingers' friction set.

    Inertias scale with the mass (the link geometry is unchanged), so a scaled
    model stays physically consistent. ``friction`` replaces every finger
    geometry's coefficient so that the pair value with an object of the same
    coefficient is that coefficient (Drake combines 2 mu1 mu2 / (mu1 + mu2)).
    ``resolution_hint`` (m) replaces the rigid hydroelastic mesh resolution of
    the fingers' spheres and capsules.
    """
    root = ET.parse(MODEL_PATH).getroot()
    for link in root.iter("link"):
        inertial = link.find("inertial")
        mass_el = inertial.find("mass")
        m0 = float(mass_el.text)
        m = m0
        if hand_model == "bh8_280":
            for suffix, mass in BH8_280_MASSES.items():
                if link.get("name").endswith(suffix):
                    m = mass
        m *= mass_scale
        mass_el.text = repr(m)
        for el in inertial.find("inertia"):
            el.text = repr(float(el.text) * m / m0)
        if friction is not None and link.get("name") != "palm":
            for tag in ("mu_dynamic", "mu_static"):
                for el in link.iter(SDF_NS + tag):
                    el.text = repr(float(friction))
        if resolution_hint is not None:
            for el in link.iter(SDF_NS + "mesh_resolution_hint"):
                el.text = repr(float(resolution_hint))
    ET.register_namespace("drake", SDF_NS[1:-1])
    return ET.tostring(root, encoding="unicode")


def add_hand(plant: MultibodyPlant, mass_scale: float = 1.0, hand_model: str = "paper",
             friction: float | None = None, resolution_hint: float | None = None):
    """Parses the hand into ``plant`` and welds its palm to the world (palm-up)."""
    parser = Parser(plant)
    (hand,) = parser.AddModelsFromString(
        hand_sdf_text(mass_scale, hand_model, friction, resolution_hint), "sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm", hand))
    return hand


def make_controller_plant(cfg: Config) -> MultibodyPlant:
    """The controllers' model: the hand alone, masses scaled by uncertainty.mass_scale.

    Continuous (no contact, no SceneGraph): controllers only evaluate M, C, G.
    """
    plant = MultibodyPlant(0.0)
    add_hand(plant, cfg.uncertainty.mass_scale, cfg.hand.model)
    plant.Finalize()
    return plant


@dataclass
class Handles:
    plant: MultibodyPlant
    scene_graph: object
    hand: object
    object_body: object = None


def build_plant(builder, cfg: Config, with_object: bool = False, p_WO=None,
                with_pedestal: bool = True) -> Handles:
    """Adds the simulated plant (discrete, SAP, hydroelastic) to ``builder``.

    The object (if any) rests on the pedestal with its centre at ``p_WO`` (m, W;
    default: above the palm centre), its axes along W's."""
    plant_config = MultibodyPlantConfig(
        time_step=cfg.plant.time_step,
        contact_model=cfg.plant.contact_model,
        discrete_contact_approximation=cfg.plant.discrete_contact_approximation,
    )
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    friction = cfg.object.friction if with_object else None
    hand = add_hand(plant, 1.0, cfg.hand.model, friction, cfg.plant.finger_resolution_hint)
    body = add_object(plant, cfg.object, p_WO, with_pedestal) if with_object else None
    plant.Finalize()
    names = [plant.get_joint(j).name() for j in plant.GetJointIndices(hand)
             if plant.get_joint(j).num_velocities() == 1]
    assert tuple(names) == JOINT_NAMES, names
    return Handles(plant, scene_graph, hand, body)


def object_inertia(o: ObjectConfig) -> SpatialInertia:
    """Solid, uniform-density inertia about the object's COM (kg, kg m^2)."""
    if o.shape == "box":
        unit = UnitInertia.SolidBox(*o.size)
    elif o.shape == "sphere":
        unit = UnitInertia.SolidSphere(o.size[0])
    else:
        unit = UnitInertia.SolidCylinder(o.size[0], o.size[1], [0, 0, 1])
    return SpatialInertia(o.mass, np.zeros(3), unit)


def object_shape(o: ObjectConfig):
    if o.shape == "box":
        return Box(*o.size)
    if o.shape == "sphere":
        return Sphere(o.size[0])
    return Cylinder(o.size[0], o.size[1])


def add_object(plant: MultibodyPlant, o: ObjectConfig, p_WO=None, with_pedestal=True):
    """A free, compliant-hydroelastic object resting on a rigid pedestal.

    The object carries the contact compliance (its modulus is the known
    stiffness of the paper's compliance model); fingers and pedestal are rigid.
    """
    model = plant.AddModelInstance("object")
    body = plant.AddRigidBody("object", model, object_inertia(o))
    props = ProximityProperties()
    AddContactMaterial(dissipation=o.hunt_crossley_dissipation,
                       friction=CoulombFriction(o.friction, o.friction),
                       properties=props)
    props.AddProperty("material", "relaxation_time", o.relaxation_time)
    AddCompliantHydroelasticProperties(resolution_hint=o.resolution_hint,
                                       hydroelastic_modulus=o.hydroelastic_modulus,
                                       properties=props)
    shape = object_shape(o)
    plant.RegisterCollisionGeometry(body, RigidTransform(), shape, "object_collision", props)
    plant.RegisterVisualGeometry(body, RigidTransform(), shape, "object_visual",
                                 np.array([0.9, 0.7, 0.2, 1.0]))
    if with_pedestal and o.pedestal_height <= 0:
        raise ValueError("object.pedestal_height is 0 (auto): resolve it first with "
                         "bh_drake.diagrams.grasp_plan(cfg), which picks the height")
    if p_WO is None:
        p_WO = [0.0, 0.0, PALM_TOP_Z + o.pedestal_height + object_half_height(o.shape, o.size)]
    p_WO = np.asarray(p_WO, float)
    plant.SetDefaultFloatingBaseBodyPose(body, RigidTransform(p_WO))
    if not with_pedestal:
        return body
    # Pedestal: a thin rigid post from the palm top up to the object's base.
    ped_props = ProximityProperties()
    AddContactMaterial(friction=CoulombFriction(0.5, 0.5), properties=ped_props)
    AddRigidHydroelasticProperties(properties=ped_props)
    ped = Box(0.02, 0.02, o.pedestal_height)
    X_WPed = RigidTransform([p_WO[0], p_WO[1], PALM_TOP_Z + o.pedestal_height / 2])
    plant.RegisterCollisionGeometry(plant.world_body(), X_WPed, ped, "pedestal_collision",
                                    ped_props)
    plant.RegisterVisualGeometry(plant.world_body(), X_WPed, ped, "pedestal_visual",
                                 np.array([0.5, 0.5, 0.5, 1.0]))
    return body
