"""SDF pieces the test hands share (tests/four_finger_hand.py, tests/gripper_hand.py)."""


def inertial(mass: float, length: float) -> str:
    """A link of ``mass`` (kg) along +z for ``length`` (m): a thin rod's inertia
    about its centre, with a floor so no axis is zero."""
    i = mass * length ** 2 / 12 + 1e-6
    return (f"<inertial><pose>0 0 {length / 2} 0 0 0</pose><mass>{mass}</mass>"
            f"<inertia><ixx>{i}</ixx><iyy>{i}</iyy><izz>1e-6</izz><ixy>0</ixy><ixz>0</ixz>"
            f"<iyz>0</iyz></inertia></inertial>")
