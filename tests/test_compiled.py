"""The compiled kernels: warm_up meets every array type a run hands them, so a
real-time loop warmed up never compiles inside a step."""
from bh_drake.compiled import KERNELS
from bh_drake.hand_interface.table import warm_up
from bh_drake.hands.paper.compiled import KERNELS as PAPER_KERNELS
from bh_drake.diagrams import build_grasp_diagram
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.load import load_config
from bh_drake.simulation import simulate


def _signatures():
    return {k.py_func.__qualname__: len(k.signatures) for k in KERNELS + PAPER_KERNELS}


def test_a_warmed_up_grasp_and_hold_compile_nothing_more():
    cfg = load_config()
    setup = make_grasp_setup(cfg)
    warm_up()
    before = _signatures()
    assert all(n >= 1 for n in before.values()), before     # warm_up calls each one
    gd = build_grasp_diagram(cfg, setup, "afim", None, "hosm")
    # Past the object law's takeover: every system that calls a kernel has run.
    t_end = setup.takeover(True) + 0.02
    res = simulate(gd.diagram, t_end, gd.station, config=cfg.simulator)
    assert res.ok, res.message
    assert _signatures() == before

