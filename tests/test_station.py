"""One station protocol (issue 35 item 5): the simulated station, the sampled
loop's and a hand's interface over LCM have the same named ports, and each
says what the simulator must do after a step."""
import numpy as np
import pytest
from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import DiagramBuilder

from bh_drake.hardware.interface import interface_adder
from bh_drake.load import load_config
from bh_drake.sampled_station import AddSampledStation
from bh_drake.scenario import Scenario
from bh_drake.station import AddHandStation, Station


def _stations(preset: str):
    sc = Scenario.of(load_config(preset))
    yield "simulated", AddHandStation(DiagramBuilder(), sc)
    yield "sampled", AddSampledStation(DiagramBuilder(), sc, None, None, 0.005, 0.003)
    yield "over LCM", interface_adder(DrakeLcm("memq://"))(DiagramBuilder(), sc)


@pytest.mark.parametrize("preset", ["bh8_280", "allegro"])
def test_every_station_is_a_station_with_the_same_ports(preset):
    stations = dict(_stations(preset))
    for kind, station in stations.items():
        assert isinstance(station, Station), kind
        assert station.torque_input().size() == station.model.num_actuators(), kind
        assert station.has_port("hand_state"), kind
    assert stations["over LCM"].step_monitor() is None     # the driver's plant, not here
    assert not stations["over LCM"].has_pedestal()


def test_the_step_monitor_stops_on_a_non_finite_state():
    builder = DiagramBuilder()
    station = AddHandStation(builder, load_config())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    step = station.step_monitor()
    assert step(context) == ""
    # SetPositions refuses NaN; a diverged step writes the state itself.
    station.plant.GetMyMutableContextFromRoot(context) \
        .get_mutable_discrete_state_vector().SetAtIndex(0, np.nan)
    assert step(context).startswith("non-finite plant state at t=0.0000 s")
