"""Writes models/allegro.sdf (the Wonik Allegro hand, v4, right) from its
published facts (bh_drake/hands/allegro/geometry.py):

    python -m bh_drake.models.generate_allegro_sdf     (or python models/generate_allegro_sdf.py)

Each link is the segment from its joint to the next (the distal: to its tip
sphere): a capsule for collision and visual, and for inertia a solid cylinder
of the link's published mass along it. Each fingertip is a sphere on its own
link, welded to the distal one. Fingers and palm are rigid hydroelastic; the
hand's links do not collide with each other. Joint and link frames are the
URDF's (a link's frame is its joint's).
"""
from pathlib import Path

import numpy as np

from bh_drake.hands.allegro import geometry as g

RESOLUTION_HINT = 0.005   # m, rigid hydroelastic meshes of spheres and capsules
FRICTION = 1.0            # rewritten by the plant builder to the object's friction
COLORS = {"index": "0.75 0.2 0.2 1", "middle": "0.2 0.6 0.2 1", "ring": "0.2 0.3 0.8 1",
          "thumb": "0.8 0.6 0.2 1"}


def _f(v) -> str:
    return " ".join(f"{x:.12g}" for x in v)


def _rpy_z_to(d) -> tuple:
    """Roll-pitch-yaw (fixed X-Y-Z) of a rotation taking +z onto direction d."""
    d = np.asarray(d, float) / np.linalg.norm(d)
    return (float(-np.arcsin(np.clip(d[1], -1, 1))), float(np.arctan2(d[0], d[2])), 0.0)


def _props() -> str:
    return (f"<drake:proximity_properties><drake:rigid_hydroelastic/>"
            f"<drake:mesh_resolution_hint>{RESOLUTION_HINT}</drake:mesh_resolution_hint>"
            f"<drake:mu_dynamic>{FRICTION}</drake:mu_dynamic>"
            f"<drake:mu_static>{FRICTION}</drake:mu_static></drake:proximity_properties>")


def _cylinder_inertial(mass: float, end) -> str:
    """A solid cylinder of radius LINK_RADIUS from the origin to ``end``."""
    length = float(np.linalg.norm(end))
    r = g.LINK_RADIUS
    axial, radial = mass * r ** 2 / 2, mass * (3 * r ** 2 + length ** 2) / 12
    return (f"<inertial><pose>{_f(np.asarray(end) / 2)} {_f(_rpy_z_to(end))}</pose>"
            f"<mass>{mass}</mass><inertia><ixx>{radial:.12g}</ixx><iyy>{radial:.12g}</iyy>"
            f"<izz>{axial:.12g}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>")


def _capsule(name: str, end, color: str) -> str:
    pose = f"<pose>{_f(np.asarray(end) / 2)} {_f(_rpy_z_to(end))}</pose>"
    shape = (f"<geometry><capsule><radius>{g.LINK_RADIUS}</radius>"
             f"<length>{float(np.linalg.norm(end)):.12g}</length></capsule></geometry>")
    return (f"<visual name='{name}_visual'>{pose}{shape}<material><diffuse>{color}</diffuse>"
            f"</material></visual><collision name='{name}_collision'>{pose}{shape}{_props()}"
            f"</collision>")


def _link_end(i: int, finger: str) -> np.ndarray:
    """The end of link i's segment: the next joint's origin, or below the tip sphere."""
    chain = g.FINGERS[finger]
    if i != chain[-1]:
        return np.asarray(g.JOINTS[i + 1].xyz, float)
    return np.array([0.0, 0.0, g.TIPS[finger] - g.TIP_RADIUS])


def _joint_and_link(i: int, finger: str) -> str:
    j = g.JOINTS[i]
    parent = "palm_link" if j.parent is None else f"link_{j.parent}"
    lo, hi = j.limits
    end = _link_end(i, finger)
    return (f"<joint name='joint_{i}' type='revolute'><pose relative_to='{parent}'>{_f(j.xyz)} "
            f"{_f(j.rpy)}</pose><parent>{parent}</parent><child>link_{i}</child><axis>"
            f"<xyz>{_f(j.axis)}</xyz><limit><lower>{lo}</lower><upper>{hi}</upper>"
            f"<effort>{g.EFFORT_LIMIT}</effort><velocity>{g.VELOCITY_LIMIT}</velocity></limit>"
            f"<dynamics><damping>{g.DAMPING}</damping></dynamics></axis></joint>\n"
            f"    <link name='link_{i}'><pose relative_to='joint_{i}'/>"
            f"{_cylinder_inertial(j.mass, end)}{_capsule(f'link_{i}', end, COLORS[finger])}"
            f"</link>")


def _tip(finger: str) -> str:
    distal = g.FINGERS[finger][-1]
    r, m = g.TIP_RADIUS, g.TIP_MASS
    i = 2 * m * r ** 2 / 5
    shape = f"<geometry><sphere><radius>{r}</radius></sphere></geometry>"
    return (f"<link name='link_{distal}_tip'><pose relative_to='link_{distal}'>0 0 "
            f"{g.TIPS[finger]} 0 0 0</pose><inertial><mass>{m}</mass><inertia><ixx>{i:.12g}"
            f"</ixx><iyy>{i:.12g}</iyy><izz>{i:.12g}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz>"
            f"</inertia></inertial><visual name='link_{distal}_tip_visual'>{shape}<material>"
            f"<diffuse>0.9 0.9 0.9 1</diffuse></material></visual>"
            f"<collision name='link_{distal}_tip_collision'>{shape}{_props()}</collision></link>\n"
            f"    <joint name='joint_{distal}_tip' type='fixed'><parent>link_{distal}</parent>"
            f"<child>link_{distal}_tip</child></joint>")


def _palm() -> str:
    (sx, sy, sz), c = g.PALM_BOX
    m = g.PALM_MASS
    shape = f"<geometry><box><size>{sx} {sy} {sz}</size></box></geometry>"
    return (f"<link name='palm_link'><inertial><pose>{_f(c)} 0 0 0</pose><mass>{m}</mass>"
            f"<inertia><ixx>{m * (sy ** 2 + sz ** 2) / 12:.12g}</ixx>"
            f"<iyy>{m * (sx ** 2 + sz ** 2) / 12:.12g}</iyy>"
            f"<izz>{m * (sx ** 2 + sy ** 2) / 12:.12g}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz>"
            f"</inertia></inertial><visual name='palm_visual'><pose>{_f(c)} 0 0 0</pose>{shape}"
            f"<material><diffuse>0.3 0.3 0.3 1</diffuse></material></visual>"
            f"<collision name='palm_collision'><pose>{_f(c)} 0 0 0</pose>{shape}"
            f"<drake:proximity_properties><drake:rigid_hydroelastic/>"
            f"<drake:mu_dynamic>0.5</drake:mu_dynamic><drake:mu_static>0.5</drake:mu_static>"
            f"</drake:proximity_properties></collision></link>")


def sdf_text() -> str:
    parts = [_palm()]
    for finger, chain in g.FINGERS.items():
        parts += [_joint_and_link(i, finger) for i in chain] + [_tip(finger)]
    links = ["palm_link"] + [f"link_{i}" for i in range(len(g.JOINTS))] + \
        [f"link_{c[-1]}_tip" for c in g.FINGERS.values()]
    members = "".join(f"<drake:member>{name}</drake:member>" for name in links)
    body = "\n    ".join(parts)
    return f"""<?xml version="1.0"?>
<!-- The Wonik Allegro hand (v4, right), from its published kinematics, limits and
     masses (bh_drake/hands/allegro/geometry.py says where each number comes from).
     Generated by models/generate_allegro_sdf.py; edit that script, not this file.
     Frames: the palm link's is the model frame; the fingers run along +z at zero
     angles and curl towards +x. Units: SI. -->
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
  <model name="allegro_hand">
    {body}
    <drake:collision_filter_group name="hand">{members}<drake:ignored_collision_filter_group>hand</drake:ignored_collision_filter_group></drake:collision_filter_group>
  </model>
</sdf>
"""


def main():
    out = Path(__file__).with_name("allegro.sdf")
    out.write_text(sdf_text())
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
