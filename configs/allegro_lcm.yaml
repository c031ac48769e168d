# The Allegro preset for the hardware path (bh-drake driver-sim --config
# allegro_lcm, joints|grasp --config allegro_lcm --lcm URL): Drake's Allegro
# messages on ALLEGRO_COMMAND / ALLEGRO_STATUS, torque mode, at the 300 Hz loop
# of lcm.control_rate, and the fingertip forces as lcmt_scope on
# ALLEGRO_TIP_FORCES. Units in bh_drake/config.py.
preset: allegro_lcm
hand:
  model: allegro
joints:
  target: [0.3, 0.6, 0.4]
# The grasp of the allegro preset: its sphere, grip and no object-space hold.
object: {shape: sphere, mass: 0.05}
grasp: {desired_force: 1.0, hold_controller: none}
# The joint HOSM's fixed-gain super-twisting at ten times the shared amplitude:
# behind the loop's sampling and delay the adaptive law (the shared preset) does
# not hold the distal joints, whose links weigh tens of grams, against the
# disturbance and the joints' damping; a fixed gain of the shared amplitude does
# not either (docs/hands.md, the Allegro over LCM).
joint_hosm: {variant: super_twisting, alpha: 30000.0}
# The driver's position mode (lcm.position_kp, position_kd; joint coordinates):
# the BH8-280's servo, 2 N m/rad and 0.05 N m s/rad for its geared motors, is
# unstable on the Allegro's links at the plant's 1 ms step (its damping gain
# over a distal link's inertia, about 1e-5 kg m^2, is 5 per step; it must stay
# under 1).
lcm: {position_kp: 0.5, position_kd: 0.005}
