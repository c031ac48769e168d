"""The hand over LCM: a driver process (``bh-drake driver-sim``, the station in
real time behind the hand's command and status messages) and the control
process (``bh-drake grasp|joints --lcm``, the same controllers against an
interface with the station's ports), and the in-process study of a sampled,
delayed control loop (``bh-drake loop-study``). docs/hardware.md."""
