"""Vectors split and joined in C++ (Drake's Selector): a port split into
named parts (a Python system's own slicing ports would each be a Python call
a step), and several ports logged by one VectorLogSink."""
from __future__ import annotations

from pydrake.systems.primitives import LogVectorOutput, Selector, SelectorParams


def AddSplit(builder, name: str, port, parts) -> dict:
    """Adds a Selector ``name`` fed by ``port``; ``parts``: (part, size) in
    the port's order, covering it. Returns {part: its output port}."""
    sizes = [size for _, size in parts]
    if sum(sizes) != port.size():
        raise ValueError(f"{name}: parts of sizes {sizes} do not cover a port of size "
                         f"{port.size()}")
    params = SelectorParams()
    params.inputs = [SelectorParams.InputPortParams(name="u", size=port.size())]
    outputs, offset = [], 0
    for part, size in parts:
        outputs.append(SelectorParams.OutputPortParams(name=part, selections=[
            SelectorParams.OutputSelection(input_port_index=0, input_offset=offset + k)
            for k in range(size)]))
        offset += size
    params.outputs = outputs
    split = builder.AddNamedSystem(name, Selector(params))
    builder.Connect(port, split.get_input_port())
    return {part: split.GetOutputPort(part) for part, _ in parts}


class LogPart:
    """One port's log inside a VectorLogSink that logs several ports joined
    (AddJoinedLogger): ``FindLog(context)`` gives its rows, like the sink's
    own. One sink's publish a step instead of one a port: each costs the
    simulator an event (benchmarks/callback_cost.py)."""

    def __init__(self, sink, lo: int, hi: int):
        self.sink, self.lo, self.hi = sink, lo, hi

    def FindLog(self, context) -> "LogRows":
        return LogRows(self.sink.FindLog(context), self.lo, self.hi)


class LogRows:
    """The rows lo:hi of a VectorLog: ``data()`` (rows x samples),
    ``sample_times()`` (s) and ``num_samples()``, as VectorLog has them."""

    def __init__(self, log, lo: int, hi: int):
        self._log, self._lo, self._hi = log, lo, hi

    def data(self):
        return self._log.data()[self._lo:self._hi]

    def sample_times(self):
        return self._log.sample_times()

    def num_samples(self) -> int:
        return self._log.num_samples()


def AddJoinedLogger(builder, name: str, ports: dict, period: float) -> dict:
    """One VectorLogSink every ``period`` s of ``ports`` ({name: port}) joined
    by a Selector ``name``; {name: its LogPart}."""
    params = SelectorParams()
    params.inputs = [SelectorParams.InputPortParams(name=part, size=port.size())
                     for part, port in ports.items()]
    params.outputs = [SelectorParams.OutputPortParams(name="joined", selections=[
        SelectorParams.OutputSelection(input_port_index=i, input_offset=k)
        for i, port in enumerate(ports.values()) for k in range(port.size())])]
    join = builder.AddNamedSystem(name, Selector(params))
    for part, port in ports.items():
        builder.Connect(port, join.GetInputPort(part))
    sink = LogVectorOutput(join.get_output_port(), builder, period)
    parts, lo = {}, 0
    for part, port in ports.items():
        parts[part], lo = LogPart(sink, lo, lo + port.size()), lo + port.size()
    return parts
