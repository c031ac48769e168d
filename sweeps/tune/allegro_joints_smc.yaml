# SMC, first order: the amplitude alpha (rad/s^2) of alpha sign(s).
# One of the Allegro hand's joint-space tuning study's three laws (hosm, smc,
# ctc: the comparison its joints experiment makes), on the Barrett studies'
# budget (24 trials x 12 draws) and their draws of the joint envelope's
# uncertainty (model-mass error x true, disturbance frequency Hz and amplitude
# N m; sweeps/tune/joints_*.yaml), the same success bound and chattering
# constraint (the 95th percentile of torque TV, N m/s), here on all 16 of its
# joints (--config allegro). lam and k (1/s) share their ranges across laws.
# Held out: the preset's gains and best.yaml on 100 fresh draws (seed 2).
experiment: joints
config: allegro
samples: 12
seed: 1
parameters:
  uncertainty.mass_scale: {uniform: [0.5, 2.0]}
  disturbance.frequency: {uniform: [0.5, 10.0]}
  disturbance.amplitude: {uniform: [0.002, 0.01]}
success:
  final_error_rad: {max: 1.0e-3}
tune:
  controller: smc
  gains:
    joint_hosm.lam: {uniform: [2.0, 100.0]}
    joint_hosm.k: {uniform: [5.0, 200.0]}
    joint_hosm.alpha: {loguniform: [1.0, 1.0e+4]}
  objective: success_lower_bound
  constraints:
    torque_tv: {p95: {max: 500.0}}
  trials: 24
  sampler: tpe
  heldout: {seed: 2, samples: 100}
