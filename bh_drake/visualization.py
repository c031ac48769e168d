"""Drake's Meshcat: live view bound to localhost, contact forces, offline replays."""
import itertools
from pathlib import Path

import numpy as np
from pydrake.geometry import (Meshcat, MeshcatParams, MeshcatVisualizer,
                              MeshcatVisualizerParams, Role)
from pydrake.math import RigidTransform
from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams

HOST = "localhost"     # Drake's default "*" listens on every interface
# The camera looks at the middle of the scene (every illustration geometry over
# the joints' ranges, scene_extent) from this direction (W: from +x, a little in
# front (-y), 50 deg above the horizon: the fingers' closing (in the y-z plane)
# is seen from the side, the horizon is out of the view and the ground grid is
# seen from above, not edge-on), as near as lets the whole scene in (Meshcat's
# default camera frames the whole grid and shows the hand as a speck).
VIEW_DIRECTION = (0.9, -0.35, 1.15)
FIELD_OF_VIEW_DEG = 75.0        # Meshcat's (three.js) default vertical field of view
ASPECT = 4 / 3                  # the page's width / height assumed (a narrower one cuts)
FRAME_MARGIN = 1.05             # the scene's box fills at most 1/1.05 of the view
# Joint positions, as fractions of each one-dof joint's range, at which the
# scene's extent is taken: open, half closed, closed (the motion is inside).
RANGE_FRACTIONS = (0.0, 0.5, 1.0)


def start_meshcat(port: int | None = None) -> Meshcat:
    """A Meshcat server on the loopback interface only; prints its URL."""
    meshcat = Meshcat(MeshcatParams(host=HOST, port=port))
    print(f"Meshcat: {meshcat.web_url()}  (remote machine: ssh -L "
          f"{meshcat.port()}:localhost:{meshcat.port()} HOST, then open that URL)",
          flush=True)
    return meshcat


def scene_extent(plant, scene_graph) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) corners (m, W) of the box that holds every illustration geometry
    of the finalized ``plant``, at its default positions and with every one-dof
    joint of finite range at each of RANGE_FRACTIONS of it (the hand's fingers,
    a pedestal's travel); free bodies at their default poses."""
    inspector = scene_graph.model_inspector()
    geometries = inspector.GetAllGeometryIds(Role.kIllustration)
    context = plant.CreateDefaultContext()
    q0 = plant.GetPositions(context)
    lo_q, hi_q = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    finite = np.isfinite(lo_q) & np.isfinite(hi_q)
    # Free bodies' coordinates have infinite limits: keep them out of the arithmetic.
    lo_q, hi_q = np.where(finite, lo_q, 0.0), np.where(finite, hi_q, 0.0)
    corners = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    points = []
    for q in [q0] + [np.where(finite, lo_q + f * (hi_q - lo_q), q0) for f in RANGE_FRACTIONS]:
        plant.SetPositions(context, q)
        for g in geometries:
            obb = inspector.GetObbInGeometryFrame(g)
            if obb is None:             # a half space has no extent
                continue
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(g))
            X_WF = (plant.EvalBodyPoseInWorld(context, body) if body is not None
                    else RigidTransform())
            X_WB = X_WF @ inspector.GetPoseInFrame(g) @ obb.pose()
            points.append(X_WB.multiply((corners * obb.half_width()).T).T)
    if not points:
        return np.zeros(3), np.zeros(3)
    points = np.vstack(points)
    return points.min(axis=0), points.max(axis=0)


def camera_pose(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """(camera, target) in W (m) that show the box lo..hi whole: aimed at its
    centre from VIEW_DIRECTION, each corner inside the field of view (on a page
    of ASPECT)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    target = (lo + hi) / 2
    back = np.asarray(VIEW_DIRECTION) / np.linalg.norm(VIEW_DIRECTION)
    right = np.cross(back, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, back)
    tan_up = np.tan(np.radians(FIELD_OF_VIEW_DEG / 2)) / FRAME_MARGIN
    corners = np.array(list(itertools.product(*zip(lo, hi)))) - target
    # A corner at depth (distance - its offset along ``back``) is in view when
    # its upward and sideways offsets are within tan_up (x ASPECT) of that depth.
    need = corners @ back + np.maximum(np.abs(corners @ up) / tan_up,
                                       np.abs(corners @ right) / (ASPECT * tan_up))
    distance = max(float(need.max()), 0.1)
    return target + distance * back, target


def frame_scene(meshcat: Meshcat, plant, scene_graph) -> None:
    """Points the camera at the whole scene (live page and recorded replays)."""
    meshcat.SetCameraPose(*camera_pose(*scene_extent(plant, scene_graph)))


def add_visualizers(builder, plant, scene_graph, meshcat: Meshcat) -> None:
    """Illustration geometry, and contact forces as arrows (hydroelastic too):
    green point-contact arrows, red hydroelastic force arrows, 100 N per metre.
    The camera is framed on the scene (``plant`` finalized)."""
    frame_scene(meshcat, plant, scene_graph)
    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                   MeshcatVisualizerParams(publish_period=1 / 64))
    ContactVisualizer.AddToBuilder(builder, plant, meshcat, ContactVisualizerParams(
        publish_period=1 / 64, newtons_per_meter=100.0, radius=0.001))


def start_recording(meshcat: Meshcat | None) -> None:
    if meshcat is not None:
        meshcat.DeleteRecording()
        meshcat.StartRecording(frames_per_second=64.0)


def write_replay(meshcat: Meshcat | None, path: Path) -> Path | None:
    """Stops the recording, publishes it as the page's animation and writes
    Meshcat's self-contained static HTML (plays offline)."""
    if meshcat is None:
        return None
    meshcat.StopRecording()
    meshcat.PublishRecording()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(meshcat.StaticHtml())
    return path
