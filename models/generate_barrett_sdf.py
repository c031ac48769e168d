"""Writes models/barrett.sdf from the paper's hand parameters.

The SDF is the artifact users read and Drake parses; this script exists so the
poses (offsets of eq. 14) and inertias (solid boxes of the link geometry) are
computed, not typed. Run it after changing a number below:

    python -m bh_drake.models.generate_barrett_sdf     (or python models/generate_barrett_sdf.py)
"""
from pathlib import Path

import numpy as np

# The paper's geometry (Section III, eq. 14-15) has one home, bh_drake.kinematics,
# which the analytic model uses too; the masses are the paper's.
from bh_drake.kinematics import (
    EFFORT_LIMIT,
    FINGER_X,
    FINGER_Y,
    H_BASE,
    L_DIST,
    L_KNUCKLE,
    L_PROX,
    LIM_DIST,
    LIM_PROX,
    LIM_SPREAD,
    LINK_RADIUS,
    Q_OFF_DIST,
    Q_OFF_PROX,
    TIP_RADIUS,
)

M_KNUCKLE, M_PROX, M_DIST = 0.03, 0.05, 0.03      # m1, m2, m3, kg
LINK_W, LINK_T = 0.02, 0.02      # link cross-section (width along x, thickness), m
PALM_SIZE = (0.12, 0.12, H_BASE)
PALM_MASS = 0.61          # BH8-280 palm; welded, so it never enters the dynamics
DAMPING = 1e-3            # N m s / rad, every joint
TIP_FRICTION = 1.0        # rewritten by the plant builder to the object's friction
# The distal capsule ends where the tip sphere begins (m along the link): a
# fingertip then touches with one contact patch, not two overlapping ones (the
# capsule's end inside the sphere doubled the patches, the SAP constraints and
# the moment the merged patches left out).
DISTAL_CAPSULE_END = L_DIST - 2 * TIP_RADIUS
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


def capsule(name, length):
    """A capsule of radius LINK_RADIUS along the link's y from 0 to ``length``."""
    # Capsule axis is the geometry's z; turn it onto the link's y (its length).
    return f"""      <collision name="{name}_collision">
        <pose>0 {length / 2:.12g} 0 {np.pi / 2:.12g} 0 0</pose>
        <geometry><capsule><radius>{LINK_RADIUS}</radius>
          <length>{length - 2 * LINK_RADIUS:.12g}</length></capsule></geometry>
{rigid_props(TIP_FRICTION)}
      </collision>"""


def tip_sphere(name):
    return f"""      <collision name="{name}_tip_collision">
        <pose>0 {L_DIST - TIP_RADIUS:.12g} 0 0 0 0</pose>
        <geometry><sphere><radius>{TIP_RADIUS}</radius></sphere></geometry>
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


def joint(name, kind, parent, child, axis=None, limits=None):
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
          <effort>{EFFORT_LIMIT}</effort><velocity>10</velocity></limit>
        <dynamics><damping>{DAMPING}</damping></dynamics>
      </axis>
    </joint>"""


def compose(X1, p, R):
    p1, R1 = X1
    return (p1 + R1 @ np.asarray(p, float), R1 @ R)


def finger(tag, base_xy, yaw, spread_axis, color):
    out = []
    X_knuckle = (np.array([base_xy[0], base_xy[1], H_BASE]), rot_z(yaw))
    X_prox = compose(X_knuckle, [0, L_KNUCKLE, 0], rot_x(Q_OFF_PROX))
    X_dist = compose(X_prox, [0, L_PROX, 0], rot_x(Q_OFF_DIST))
    out.append(link(f"{tag}_knuckle_link", X_knuckle, M_KNUCKLE, L_KNUCKLE, color))
    out.append(link(f"{tag}_proximal_link", X_prox, M_PROX, L_PROX, color,
                    capsule(f"{tag}_proximal", L_PROX)))
    out.append(link(f"{tag}_distal_link", X_dist, M_DIST, L_DIST, color,
                    capsule(f"{tag}_distal", DISTAL_CAPSULE_END) + "\n" + tip_sphere(tag)))
    if spread_axis is None:
        out.append(joint(f"{tag}_knuckle_weld", "fixed", "palm", f"{tag}_knuckle_link"))
    else:
        out.append(joint(f"{tag}_spread", "revolute", "palm", f"{tag}_knuckle_link",
                         spread_axis, LIM_SPREAD))
    out.append(joint(f"{tag}_proximal", "revolute", f"{tag}_knuckle_link",
                     f"{tag}_proximal_link", "1 0 0", LIM_PROX))
    out.append(joint(f"{tag}_distal", "revolute", f"{tag}_proximal_link",
                     f"{tag}_distal_link", "1 0 0", LIM_DIST))
    return "\n".join(out)


def palm():
    sx, sy, sz = PALM_SIZE
    ixx, iyy, izz = box_inertia(PALM_MASS, sx, sy, sz)
    return f"""    <link name="palm">
      <inertial>
        <pose>0 0 {sz / 2} 0 0 0</pose>
        <mass>{PALM_MASS}</mass>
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


def main():
    fingers = [
        finger("f1", (-FINGER_X, FINGER_Y), 0.0, "0 0 1", "0.75 0.2 0.2 1"),
        finger("f2", (FINGER_X, FINGER_Y), 0.0, "0 0 -1", "0.2 0.6 0.2 1"),
        finger("f3", (0.0, -FINGER_Y), np.pi, None, "0.2 0.3 0.8 1"),
    ]
    members = "\n".join(
        f"      <drake:member>{t}_{l}_link</drake:member>"
        for t in ("f1", "f2", "f3") for l in ("knuckle", "proximal", "distal"))
    text = f"""<?xml version="1.0"?>
<!-- Barrett Hand of Hasan, Vepa, Shaheed (eq. 14-15, Section III).
     Generated by models/generate_barrett_sdf.py; edit that script, not this file.
     Frames: the palm frame is the model frame, z along the palm normal, palm top
     at z = {H_BASE} m. F1/F2 bases at (-/+{FINGER_X}, +{FINGER_Y}) m, F3 at (0, -{FINGER_Y}) m.
     Each link's y axis runs along its length (outward at zero angles), x is
     its flexion axis. Units: SI. -->
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="barrett_hand">
{palm()}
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
    out = Path(__file__).with_name("barrett.sdf")
    out.write_text(text)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
