# The Allegro hand's grasp force control (four tips on a sphere, the allegro
# preset) over the object and the controller's knowledge of it: mass (kg),
# contact modulus (Pa, log-uniform), friction, the desired normal force a tip
# (N) and the stiffness estimate's error (x true, log-uniform), on the preset's
# 25 mm sphere (its planner also grasps upright cylinders and boxes,
# hands/allegro/grasp.py; they are not sampled here).
# The ranges are the Barrett study's scaled to the Allegro's 0.7 N m motors and
# its 1 N preset grip: F_d from 0.6 to 1.5 N a tip (the grip check refuses more
# at this grasp), masses up to 0.1 kg (four tips at 0.6 N and friction 0.5 carry
# 1.2 N, the heaviest sphere weighs 0.98 N); a sample the grasp setup refuses is
# an error row, reported as a refusal.
# Success: the Barrett study's bounds, with their reasons
# (sweeps/grasp_robustness.yaml), but the force error's: 0.2 N there is 1.3-4%
# of F_d, so here 4% of the preset's F_d, 0.04 N.
experiment: grasp
config: allegro
controllers: [afim, imc, imc_surface]
samples: 100
seed: 1
base:
  grasp.hold_time: 2.0
parameters:
  object.mass: {uniform: [0.02, 0.1]}
  object.hydroelastic_modulus: {loguniform: [1.0e+5, 1.0e+7]}
  object.friction: {uniform: [0.5, 1.2]}
  grasp.desired_force: {uniform: [0.6, 1.5]}
  grasp.stiffness_scale: {loguniform: [0.5, 2.0]}
success:
  force_ss_error_n: {max: 0.04}
  object_dropped: {equals: false}
  support_removed_drift_mm: {max: 1.0}
  contact_slip_mm: {max: 2.0}
  object_rotation_deg: {max: 2.0}
