# AFIM: the impedance and its adaptive gains.
# One of the Allegro hand's grasp tuning study's two laws (afim, imc), on the
# Barrett studies' budget (24 trials x 12 draws), the draws and bounds of
# sweeps/allegro_grasp_robustness.yaml (its preset's 25 mm sphere; object mass
# kg, contact modulus Pa, friction, F_d N a tip, the stiffness estimate's
# error x true), the impedance's ranges of sweeps/tune/grasp_*.yaml.
# Held out: the preset's gains and best.yaml on 100 fresh draws (seed 2).
experiment: grasp
config: allegro
samples: 12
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
tune:
  controller: afim
  gains:
    impedance.mass: {loguniform: [0.1, 5.0]}
    impedance.damping: {loguniform: [50.0, 2000.0]}
    impedance.stiffness: {loguniform: [50.0, 5000.0]}
    afim.kp0: {loguniform: [0.02, 2.0]}
    afim.alpha1: {loguniform: [1.0e+3, 1.0e+5]}
    afim.alpha2: {loguniform: [0.5, 50.0]}
  objective: success_lower_bound
  trials: 24
  sampler: tpe
  heldout: {seed: 2, samples: 100}
