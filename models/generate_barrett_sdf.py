"""Writes models/barrett.sdf (the paper's hand) and models/bh8_280.sdf (Barrett's
BH8-280) from their parameter tables.

The SDF is the artifact users read and Drake parses; this script exists so the
poses (offsets of eq. 14) and inertias (solid boxes of the link geometry) are
computed, not typed. Run it after changing a number below:

    python -m bh_drake.models.generate_barrett_sdf     (or python models/generate_barrett_sdf.py)
    ... --model bh8_280                                 (one model only; default: both)
"""
import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# The geometry (lengths, offsets, limits) has one home, bh_drake.hands.paper.kinematics, which
# the analytic model uses too.
from bh_drake.hands.bh8_280.geometry import BH8_280
from bh_drake.hands.paper.kinematics import PAPER, HandGeometry


@dataclass(frozen=True)
class HandModel:
    geometry: HandGeometry
    masses: tuple             # (palm, knuckle, proximal, distal), kg
    file: str
    title: str                # the SDF's first comment line


MODELS = {
    # The paper's m1, m2, m3; the palm is the BH8-280's (welded: never in the dynamics).
    "paper": HandModel(PAPER, (0.61, 0.03, 0.05, 0.03), "barrett.sdf",
                       "Barrett Hand of Hasan, Vepa, Shaheed (eq. 14-15, Section III)."),
    # Barrett's published masses (jhu-lcsr barrett_model, hand.urdf.xacro). Its
    # inertias are not used: its proximal inertia equals its knuckle's (a copy);
    # every inertia here is the solid box of the link, as for the paper's hand.
    "bh8_280": HandModel(BH8_280, (0.50573, 0.14109, 0.062139, 0.041377), "bh8_280.sdf",
                         "Barrett BH8-280 (jhu-lcsr barrett_model masses and lengths)."),
}

LINK_W, LINK_T = 0.02, 0.02      # link cross-section (width along x, thickness), m
PALM_XY = (0.12, 0.12)    # m; the palm's height is the geometry's h_base
DAMPING = 1e-3            # N m s / rad, every joint
TIP_FRICTION = 1.0        # rewritten by the plant builder to the object's friction
RESOLUTION_HINT = 0.005   # m, rigid hydroelastic meshes of spheres and capsules


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rpy(R):
    """Roll-pitch-yaw (SDF's fixed-axis X-Y-Z) of a rotation matrix."""
    pitch = np.arcsin(-np.clip(R[2, 0], -1, 1))
    roll = np.arctan2(R[2, 1], R[2, 2])
    yaw = np.arctan2(R[1, 0], R[0, 0])
    return roll, pitch, yaw


def pose(p, R):
    r, pi, y = rpy(R)
    v = [*p, r, pi, y]
    return " ".join(f"{x:.12g}" for x in v)


def box_inertia(m, sx, sy, sz):
    return (m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12,
            m * (sx**2 + sy**2) / 12)


def inertial(m, length):
    ixx, iyy, izz = box_inertia(m, LINK_W, length, LINK_T)
    return f"""      <inertial>
        <pose>0 {length / 2:.12g} 0 0 0 0</pose>
        <mass>{m:.12g}</mass>
        <inertia><ixx>{ixx:.12g}</ixx><iyy>{iyy:.12g}</iyy><izz>{izz:.12g}</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>"""


def visual(name, length, color):
    return f"""      <visual name="{name}_visual">
        <pose>0 {length / 2:.12g} 0 0 0 0</pose>
        <geometry><box><size>{LINK_W} {length:.12g} {LINK_T}</size></box></geometry>
        <material><diffuse>{color}</diffuse></material>
      </visual>"""


def rigid_props(mu):
    return f"""          <drake:proximity_properties>
            <drake:rigid_hydroelastic/>
            <drake:mesh_resolution_hint>{RESOLUTION_HINT}</drake:mesh_resolution_hint>
            <drake:mu_dynamic>{mu}</drake:mu_dynamic>
            <drake:mu_static>{mu}</drake:mu_static>
          </drake:proximity_properties>"""


def capsule(g: HandGeometry, name, length):
    """A capsule of radius g.link_radius along the link's y from 0 to ``length``."""
    # Capsule axis is the geometry's z; turn it onto the link's y (its length).
    return f"""      <collision name="{name}_collision">
        <pose>0 {length / 2:.12g} 0 {np.pi / 2:.12g} 0 0</pose>
        <geometry><capsule><radius>{g.link_radius}</radius>
          <length>{length - 2 * g.link_radius:.12g}</length></capsule></geometry>
{rigid_props(TIP_FRICTION)}
      </collision>"""


def tip_sphere(g: HandGeometry, name):
    return f"""      <collision name="{name}_tip_collision">
        <pose>0 {g.l_dist - g.tip_radius:.12g} 0 0 0 0</pose>
        <geometry><sphere><radius>{g.tip_radius}</radius></sphere></geometry>
{rigid_props(TIP_FRICTION)}
      </collision>"""


def link(name, X, m, length, color, collisions=""):
    p, R = X
    return f"""    <link name="{name}">
      <pose>{pose(p, R)}</pose>
{inertial(m, length)}
{visual(name, length, color)}
{collisions}
    </link>"""


def joint(name, kind, parent, child, axis=None, limits=None, effort=None):
    if kind == "fixed":
        return f"""    <joint name="{name}" type="fixed">
      <parent>{parent}</parent><child>{child}</child>
    </joint>"""
    lo, hi = limits
    return f"""    <joint name="{name}" type="revolute">
      <parent>{parent}</parent><child>{child}</child>
      <axis>
        <xyz>{axis}</xyz>
        <limit><lower>{lo:.12g}</lower><upper>{hi:.12g}</upper>
          <effort>{effort}</effort><velocity>10</velocity></limit>
        <dynamics><damping>{DAMPING}</damping></dynamics>
      </axis>
    </joint>"""


def compose(X1, p, R):
    p1, R1 = X1
    return (p1 + R1 @ np.asarray(p, float), R1 @ R)


def finger(model: HandModel, tag, base_xy, yaw, spread_axis, color):
    g, (_, m_knuckle, m_prox, m_dist) = model.geometry, model.masses
    out = []
    X_knuckle = (np.array([base_xy[0], base_xy[1], g.h_base]), rot_z(yaw))
    X_prox = compose(X_knuckle, [0, g.l_knuckle, 0], rot_x(g.q_off_prox))
    X_dist = compose(X_prox, [0, g.l_prox, 0], rot_x(g.q_off_dist))
    # The distal capsule ends where the tip sphere begins: a fingertip then touches
    # with one contact patch, not two overlapping ones (the capsule's end inside
    # the sphere doubled the patches, the SAP constraints and the moment the
    # merged patches left out).
    distal_capsule_end = g.l_dist - 2 * g.tip_radius
    out.append(link(f"{tag}_knuckle_link", X_knuckle, m_knuckle, g.l_knuckle, color))
    out.append(link(f"{tag}_proximal_link", X_prox, m_prox, g.l_prox, color,
                    capsule(g, f"{tag}_proximal", g.l_prox)))
    out.append(link(f"{tag}_distal_link", X_dist, m_dist, g.l_dist, color,
                    capsule(g, f"{tag}_distal", distal_capsule_end) + "\n"
                    + tip_sphere(g, tag)))
    if spread_axis is None:
        out.append(joint(f"{tag}_knuckle_weld", "fixed", "palm", f"{tag}_knuckle_link"))
    else:
        out.append(joint(f"{tag}_spread", "revolute", "palm", f"{tag}_knuckle_link",
                         spread_axis, g.lim_spread, g.effort_limit))
    out.append(joint(f"{tag}_proximal", "revolute", f"{tag}_knuckle_link",
                     f"{tag}_proximal_link", "1 0 0", g.lim_prox, g.effort_limit))
    out.append(joint(f"{tag}_distal", "revolute", f"{tag}_proximal_link",
                     f"{tag}_distal_link", "1 0 0", g.lim_dist, g.effort_limit))
    return "\n".join(out)


def palm(model: HandModel):
    sx, sy, sz = (*PALM_XY, model.geometry.h_base)
    mass = model.masses[0]
    ixx, iyy, izz = box_inertia(mass, sx, sy, sz)
    return f"""    <link name="palm">
      <inertial>
        <pose>0 0 {sz / 2} 0 0 0</pose>
        <mass>{mass}</mass>
        <inertia><ixx>{ixx:.12g}</ixx><iyy>{iyy:.12g}</iyy><izz>{izz:.12g}</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <visual name="palm_visual">
        <pose>0 0 {sz / 2} 0 0 0</pose>
        <geometry><box><size>{sx} {sy} {sz}</size></box></geometry>
        <material><diffuse>0.3 0.3 0.3 1</diffuse></material>
      </visual>
      <collision name="palm_collision">
        <pose>0 0 {sz / 2} 0 0 0</pose>
        <geometry><box><size>{sx} {sy} {sz}</size></box></geometry>
        <drake:proximity_properties>
          <drake:rigid_hydroelastic/>
          <drake:mu_dynamic>0.5</drake:mu_dynamic>
          <drake:mu_static>0.5</drake:mu_static>
        </drake:proximity_properties>
      </collision>
    </link>"""


def sdf_text(model: HandModel) -> str:
    g = model.geometry
    fingers = [
        finger(model, "f1", (-g.finger_x, g.finger_y), 0.0, "0 0 1", "0.75 0.2 0.2 1"),
        finger(model, "f2", (g.finger_x, g.finger_y), 0.0, "0 0 -1", "0.2 0.6 0.2 1"),
        finger(model, "f3", (0.0, -g.finger_y), np.pi, None, "0.2 0.3 0.8 1"),
    ]
    members = "\n".join(
        f"      <drake:member>{t}_{l}_link</drake:member>"
        for t in ("f1", "f2", "f3") for l in ("knuckle", "proximal", "distal"))
    return f"""<?xml version="1.0"?>
<!-- {model.title}
     Generated by models/generate_barrett_sdf.py; edit that script, not this file.
     Frames: the palm frame is the model frame, z along the palm normal, palm top
     at z = {g.h_base} m. F1/F2 bases at (-/+{g.finger_x}, +{g.finger_y}) m, F3 at (0, -{g.finger_y}) m.
     Each link's y axis runs along its length (outward at zero angles), x is
     its flexion axis. Units: SI. -->
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="barrett_hand">
{palm(model)}
{fingers[0]}
{fingers[1]}
{fingers[2]}
    <drake:collision_filter_group name="hand">
      <drake:member>palm</drake:member>
{members}
      <drake:ignored_collision_filter_group>hand</drake:ignored_collision_filter_group>
    </drake:collision_filter_group>
  </model>
</sdf>
"""


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", choices=tuple(MODELS), action="append",
                        help="write only this model (repeatable; default: all)")
    for name in parser.parse_args(argv).model or MODELS:
        out = Path(__file__).with_name(MODELS[name].file)
        out.write_text(sdf_text(MODELS[name]))
        print(f"wrote {out}")


if __name__ == "__main__":
    main()
