"""Meshcat in a real headless browser (Debian's chromium, driven by playwright):
the live page of a running simulation has the hand's and the object's geometry in
its three.js scene and a screenshot that is not blank; the offline replay.html
holds the recorded animation; the server listens on loopback only."""
import socket
import subprocess
import sys
import time
from pathlib import Path

import browser_util as bu
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent

HAND = "/drake/visualizer/barrett_hand"
FINGERS = [f"{HAND}/f{i}_{link}" for i in (1, 2, 3)
           for link in ("knuckle_link", "proximal_link", "distal_link")]
HAND_PATHS = [f"{HAND}/palm", *FINGERS]
OBJECT = "/drake/visualizer/object"
# Looking down at the hand (palm at the origin, fingers up), in Drake's world frame.
CAMERA = ([0.3, -0.3, 0.3], [0.0, 0.0, 0.08])


@pytest.fixture(scope="module")
def browser():
    sync_api = bu.require_browser()
    with sync_api.sync_playwright() as p:
        b = bu.launch(p)
        yield b
        b.close()


@pytest.fixture
def meshcat():
    from bh_drake.visualization import start_meshcat
    m = start_meshcat()
    yield m
    del m


def open_live(browser, meshcat):
    """The live page, connected, and a settled screenshot of its empty scene."""
    meshcat.SetCameraPose(*CAMERA)
    page = bu.new_page(browser)
    page.goto(meshcat.web_url(), wait_until="load")
    page.wait_for_function("() => window.viewer && viewer.connection && "
                           "viewer.connection.readyState === WebSocket.OPEN")
    assert not page.evaluate("() => 'drake' in viewer.scene_tree.children")
    return page, bu.stable_screenshot(page)


def assert_not_blank(page, img, empty):
    # The empty scene itself is rendered (gradient background, grid, axes)...
    assert np.ptp(empty.reshape(-1, 3), axis=0).max() > 40, "WebGL drew nothing"
    # ...and the simulated geometry covers clearly more of it.
    n = bu.changed_pixels(img, empty)
    print(f"non-background pixels: {n} of {img.shape[0] * img.shape[1]} "
          f"(empty-scene control: 0)")
    assert n > 0.01 * img.shape[0] * img.shape[1], n
    return n


def test_live_page_shows_the_hand(browser, meshcat):
    from bh_drake.load import load_config
    from bh_drake.experiments.joints import simulate_joint_controller
    page, empty = open_live(browser, meshcat)
    cfg = load_config(overrides=["duration=0.3", "joints.ramp_time=0.1"])
    run = simulate_joint_controller(cfg, "hosm", meshcat)
    assert run.status.ok, run.status.message
    tree = bu.wait_for_meshes(page, HAND_PATHS)
    assert tree[HAND] >= len(HAND_PATHS)
    assert OBJECT not in tree
    assert_not_blank(page, bu.stable_screenshot(page), empty)
    assert page.errors == []
    page.context.close()


def test_live_page_shows_hand_and_object_of_a_grasp(browser, meshcat):
    from bh_drake.load import load_config
    from bh_drake.experiments.grasp import simulate_grasp
    page, empty = open_live(browser, meshcat)
    cfg = load_config(overrides=["grasp.hold_time=0.5", "grasp.takeover_time=0.1",
                                 "grasp.withdraw_time=0.1", "grasp.unsupported_time=0.1",
                                 "grasp.controllers=[afim]"])
    run = simulate_grasp(cfg, "afim", meshcat)
    assert run.status.ok, run.status.message
    tree = bu.wait_for_meshes(page, [*HAND_PATHS, OBJECT])
    assert tree[OBJECT] >= 1
    assert_not_blank(page, bu.stable_screenshot(page), empty)
    assert page.errors == []
    page.context.close()


ANIMATION_JS = """() => {
  const a = viewer.animator;
  return {actions: a.actions.length, duration: a.duration,
          clip_durations: a.actions.map(x => x.getClip().duration),
          roots: a.actions.map(x => x.getRoot().name),
          playing: a.playing};
}"""

# Pauses, seeks to the start and to the end; names of the links whose world pose
# differs by more than 1 mm / 1e-3 between the two.
MOVED_JS = """() => {
  const a = viewer.animator;
  a.pause();
  const poses = () => a.actions.map(x => {
    const o = x.getRoot(); o.updateMatrixWorld(true); return o.matrixWorld.elements.slice(); });
  a.seek(0);
  const start = poses();
  a.seek(a.duration);
  const end = poses();
  return a.actions.map(x => x.getRoot().name).filter((name, i) =>
    start[i].some((v, j) => Math.abs(v - end[i][j]) > 1e-3));
}"""


def test_replay_html_plays_offline(browser, tmp_path):
    p = subprocess.run([sys.executable, "-m", "bh_drake", "joints", "--out", str(tmp_path),
                        "--meshcat", "--set", "duration=0.3", "--set",
                        "joints.ramp_time=0.1"],
                       cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr[-2000:]
    replay = tmp_path / "replay.html"
    assert replay.is_file()

    page = bu.new_page(browser, offline=True)
    outside = []        # every request that is not the file itself or inline data

    def block(route):
        outside.append(route.request.url)
        route.abort()
    page.context.route(lambda url: not url.startswith(("file:", "data:", "blob:")), block)
    page.on("websocket", lambda ws: outside.append(ws.url))
    page.goto(replay.as_uri(), wait_until="load")
    # The page replays its embedded commands (fetches of data: URLs), the last
    # of them set_animation, which loads the clips into viewer.animator.
    page.wait_for_function("() => window.viewer && viewer.animator.actions.length > 0 "
                           "&& viewer.animator.duration > 0", polling=100)
    bu.wait_for_meshes(page, HAND_PATHS)
    anim = page.evaluate(ANIMATION_JS)
    print("animation:", {k: v for k, v in anim.items() if k not in ("roots", "clip_durations")})
    assert 0.2 <= anim["duration"] <= 0.4, anim["duration"]      # the 0.3 s run
    assert set(anim["roots"]) >= {f.rsplit("/", 1)[1] for f in FINGERS}, anim["roots"]
    # The clips move the hand: poses of the animated links at the start and end.
    moved = page.evaluate(MOVED_JS)
    print("links moved by the animation:", moved)
    assert len(moved) >= 3, moved
    assert outside == []
    assert page.errors == []
    page.context.close()


# ---- loopback only (no browser) ---------------------------------------------------

def test_socket_parser_finds_own_listeners():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as lo, \
            socket.socket(socket.AF_INET, socket.SOCK_STREAM) as wild:
        lo.bind(("127.0.0.1", 0))
        lo.listen()
        wild.bind(("0.0.0.0", 0))       # bound, never connected to anything
        wild.listen()
        port = lo.getsockname()[1]
        assert bu.listening_sockets(port) == [("127.0.0.1", port)]
        assert bu.is_loopback("127.0.0.1")
        wport = wild.getsockname()[1]
        assert bu.listening_sockets(wport) == [("0.0.0.0", wport)]
        assert not bu.is_loopback("0.0.0.0")
    if socket.has_ipv6:
        try:
            s6 = socket.socket(socket.AF_INET6, socket.SOCK_STREAM)
            s6.bind(("::1", 0))
        except OSError:
            return                      # no IPv6 loopback on this machine
        with s6:
            s6.listen()
            port6 = s6.getsockname()[1]
            assert bu.listening_sockets(port6) == [("::1", port6)]
            assert bu.is_loopback("::1") and not bu.is_loopback("::")


def test_meshcat_listens_on_loopback_only(meshcat):
    for _ in range(100):                              # up to ~5 s
        if found := bu.listening_sockets(meshcat.port()):
            break
        time.sleep(0.05)
    assert found, f"nothing listens on {meshcat.port()}"
    print("meshcat listens on", found)
    assert all(bu.is_loopback(addr) for addr, _ in found), found


def _control_page(path: Path, cfg, fixture=None) -> None:
    """An empty scene seen from the camera the run's replay was framed with
    (the same plant's extent), so grid and background match."""
    from pydrake.systems.framework import DiagramBuilder

    from bh_drake.plant import add_plant
    from bh_drake.visualization import frame_scene, start_meshcat
    plant, scene_graph, _, _ = add_plant(DiagramBuilder(), cfg, None, fixture)
    control = start_meshcat()
    frame_scene(control, plant, scene_graph)
    path.write_text(control.StaticHtml())


def _on_border(changed: np.ndarray) -> int:
    """How many pixels of the screenshot's outermost ring show the scene."""
    return int(changed[0].sum() + changed[-1].sum() + changed[:, 0].sum()
               + changed[:, -1].sum())


def test_replay_opens_framed_on_the_hand(browser, tmp_path):
    """The replay's default view is framed on the scene: no part of the hand is
    cut off at a 640 x 480 screenshot's edges (against a control page), and it
    is not a speck: >= 4% of the view (the open hand, fingers flat, is 0.4 m
    long and thin; a closer camera cut a finger off)."""
    from bh_drake.load import load_config
    p = subprocess.run([sys.executable, "-m", "bh_drake", "joints", "--out", str(tmp_path),
                        "--meshcat", "--set", "duration=0.3", "--set", "joints.ramp_time=0.1"],
                       cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr[-2000:]
    _control_page(tmp_path / "empty.html", load_config())
    shots = {}
    for name in ("replay", "empty"):
        page = bu.new_page(browser, offline=True)
        page.goto((tmp_path / f"{name}.html").as_uri(), wait_until="load")
        page.wait_for_function("() => window.viewer !== undefined", polling=100)
        if name == "replay":
            bu.wait_for_meshes(page, HAND_PATHS)
        shots[name] = bu.stable_screenshot(page)
        assert page.errors == []
        page.context.close()
    share = bu.changed_pixels(shots["replay"], shots["empty"]) / shots["empty"][..., 0].size
    print(f"hand covers {100 * share:.1f}% of the replay's default view")
    assert share >= 0.04, share
    changed = np.any(np.abs(shots["replay"].astype(int) - shots["empty"].astype(int)) > 16,
                     axis=-1)
    assert _on_border(changed) == 0
