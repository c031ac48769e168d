# AFIM: the impedance filter and the adaptive X_d's gains.
# One of the grasp tuning study's two laws (afim, imc): the same budget
# (24 trials x 12 draws, the joints study's), the same draws of
# grasp_robustness's uncertainty (the object's mass kg, contact modulus Pa,
# friction, shape, F_d N and the stiffness estimate's error x true;
# sweeps/grasp_robustness.yaml), the same success bounds. Both search the
# impedance filter (eq. 32: M_I kg, B_I N s/m, K_I N/m) on the same ranges;
# AFIM also its adaptation gains (eq. 36-37).
# Held out: the preset's gains and best.yaml on 100 fresh draws (seed 2).
experiment: grasp
samples: 12
seed: 1
base:
  grasp.hold_time: 2.0
parameters:
  object.mass: {uniform: [0.05, 0.3]}
  object.hydroelastic_modulus: {loguniform: [1.0e+5, 1.0e+7]}
  object.friction: {uniform: [0.4, 1.2]}
  object.shape: {choice: [box, sphere, cylinder]}
  grasp.desired_force: {uniform: [5.0, 15.0]}
  grasp.stiffness_scale: {loguniform: [0.5, 2.0]}
success:
  force_ss_error_n: {max: 0.2}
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
