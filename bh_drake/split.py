"""A vector port split into named parts in C++ (Drake's Selector): a Python
system's own slicing ports would each be a Python call a step."""
from __future__ import annotations

from pydrake.systems.primitives import Selector, SelectorParams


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
