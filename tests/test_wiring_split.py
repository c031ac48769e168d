"""The C++ splits and the joined logger of the diagrams (issue 21): the ports the
controllers and loggers read are the same values as the Python systems' own
ports, and a port's log in the joined sink is the one its own sink would keep."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, Sine

from bh_drake.bench import advance_paired
from bh_drake.diagrams import build_grasp_diagram, build_joint_tracking_diagram
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.load import load_config
from bh_drake.simulation import _Run, simulate
from bh_drake.split import AddJoinedLogger, AddSplit



def test_a_split_whose_parts_do_not_cover_the_port_is_refused():
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource(np.arange(5.0)))
    with pytest.raises(ValueError, match=r"sizes \[2, 2\] do not cover a port of size 5"):
        AddSplit(builder, "split", src.get_output_port(), [("a", 2), ("b", 2)])


def test_a_split_gives_each_part_its_slice():
    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource(np.arange(5.0)))
    parts = AddSplit(builder, "split", src.get_output_port(), [("a", 2), ("b", 3)])
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    split = diagram.GetSubsystemByName("split")
    sub = split.GetMyContextFromRoot(context)
    assert parts["a"].Eval(sub).tolist() == [0.0, 1.0]
    assert parts["b"].Eval(sub).tolist() == [2.0, 3.0, 4.0]


@pytest.fixture(scope="module")
def gripping():
    """The default grasp (AFIM), 0.4 s into its grip phase: the fingers press."""
    cfg = load_config()
    setup = make_grasp_setup(cfg)
    gd = build_grasp_diagram(cfg, setup, "afim", log=())
    res = simulate(gd.diagram, setup.t_grasp + 0.4, gd.station, config=cfg.simulator)
    assert res.ok, res.message
    return gd, res.context


def _ctx(system, root):
    return system.GetMyContextFromRoot(root)


def test_the_stations_sensor_ports_are_the_sensors_own(gripping):
    gd, root = gripping
    station = gd.station.system
    sensor = station.GetSubsystemByName("contact_force_sensor")
    assert np.all(gd.station.port("normal_forces").Eval(_ctx(station, root)) > 0.5)
    for name, size in sensor.parts:
        exported = gd.station.port(name).Eval(_ctx(station, root))
        own = sensor.GetOutputPort(name).Eval(_ctx(sensor, root))
        assert exported.shape == (size,) and np.array_equal(exported, own), name


def test_the_grip_chains_split_ports_are_its_systems_own(gripping):
    gd, root = gripping
    d = gd.diagram
    tip, split = d.GetSubsystemByName("fingertip_reference"), \
        d.GetSubsystemByName("fingertip_reference_split")
    for name in ("desired_state", "desired_acceleration"):
        own = tip.GetOutputPort(name).Eval(_ctx(tip, root))
        assert np.array_equal(split.GetOutputPort(name).Eval(_ctx(split, root)), own), name
    assert np.any(tip.GetOutputPort("desired_acceleration").Eval(_ctx(tip, root)) != 0.0)
    filt = d.GetSubsystemByName("impedance_filter")
    state = _ctx(filt, root).get_discrete_state()
    for k, name in enumerate(("regulated_position", "regulated_rate",
                              "regulated_acceleration")):
        assert np.array_equal(filt.GetOutputPort(name).Eval(_ctx(filt, root)),
                              state.get_vector(k).get_value()), name
    supervisor = d.GetSubsystemByName("phase_supervisor")
    assert supervisor.GetOutputPort("phase").Eval(_ctx(supervisor, root)).tolist() == [1.0]


def test_a_joined_logger_gives_each_port_the_log_its_own_sink_would():
    builder = DiagramBuilder()
    a = builder.AddSystem(Sine(np.ones(2), np.array([1.0, 3.0]), np.zeros(2)))
    b = builder.AddSystem(ConstantVectorSource(np.array([7.0, 8.0, 9.0])))
    ports = {"a": a.get_output_port(0), "b": b.get_output_port()}
    joined = AddJoinedLogger(builder, "logged", ports, 0.01)
    alone = {name: LogVectorOutput(port, builder, 0.01) for name, port in ports.items()}
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(0.2)
    ctx = sim.get_context()
    for name in ports:
        got, want = joined[name].FindLog(ctx), alone[name].FindLog(ctx)
        assert got.num_samples() == want.num_samples() == 21
        assert np.array_equal(got.sample_times(), want.sample_times())
        assert np.array_equal(got.data(), want.data()), name


def test_runs_advanced_in_pieces_side_by_side_end_as_one_run_does():
    """bench.advance_paired (the paired timings): pieces of 20 ms, two runs
    taking turns, leave each where one uninterrupted run ends, to the bit."""
    cfg = load_config(overrides=["duration=0.25", "joints.ramp_time=0.2"])
    runs = {}
    for name in ("a", "b", "whole"):
        jd = build_joint_tracking_diagram(cfg, "hosm")
        runs[name] = (_Run(jd.diagram, jd.station, [], 10, cfg.simulator), jd)
    cpu = advance_paired({k: runs[k][0] for k in ("a", "b")}, {"first": 0.1, "second": 0.25})
    assert set(cpu) == {"a", "b"} and set(cpu["a"]) == {"first", "second"}
    runs["whole"][0].advance(0.25)
    states = {k: jd.station.plant.GetPositionsAndVelocities(
        jd.station.plant.GetMyContextFromRoot(run.simulator.get_context()))
        for k, (run, jd) in runs.items()}
    assert np.array_equal(states["a"], states["whole"])
    assert np.array_equal(states["b"], states["whole"])
    assert runs["a"][0].simulator.get_context().get_time() == 0.25
