# The BH8-280 preset for the hardware path (bh-drake driver-sim, grasp --lcm):
# retuned for a 300 Hz loop with a few milliseconds of latency, where the
# bh8_280 preset's grip drops the box (docs/hardware.md, the period x delay map),
# and point contact so the driver's plant keeps real time on a small host.
# Units in bh_drake/config.py.
preset: bh8_280_lcm
hand:
  model: bh8_280
  driver: !ClutchDriver {}
# F_d 1.2 N, not the bh8_280 preset's 1.8: the sampled, delayed loop overshoots F_d, and
# at 1.8 N (99% of the box's clutch-limited force) F3's motor torque reached the 0.5 N m
# breakaway, its clutch let go and the grip dropped the box (docs/hardware.md).
grasp: {desired_force: 1.2, hold_controller: none}
plant: {contact_model: point}
# The impedance filter's fast pole (B_I / M_I against the contact) slowed ten-fold:
# at a 3.3 ms step its explicit update is near its stability limit with M_I = 0.5.
impedance: {mass: 5.0}
# The joint HOSM's fixed-gain super-twisting (no adaptation): the adaptive gain
# winds up on the sampled, delayed error.
joint_hosm: {alpha_max: 3000.0, adapt_rate: 0.0}
