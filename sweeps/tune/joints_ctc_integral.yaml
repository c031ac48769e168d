# CTC with an integral term (the super-twisting has one, its z): the poles -lam, -k and
# -integral_pole (1/s); no robust term.
# One of the joint-space tuning study's six laws (hosm, hosm_fixed, smc,
# smc_adaptive, ctc, ctc_integral): every law gets the same budget (24 trials x 12 draws),
# the same draws of the joint envelope's uncertainty (model-mass error x true,
# disturbance frequency Hz and amplitude N m; sweeps/joints_envelope.yaml, here
# drawn rather than gridded), the same success bound and the same chattering
# constraint (the 95th percentile of torque TV, N m/s). lam and k (1/s) share
# their ranges across laws; each law searches its own robust-term gains.
# Held out: the preset's gains and best.yaml on 100 fresh draws (seed 2).
experiment: joints
samples: 12
seed: 1
parameters:
  uncertainty.mass_scale: {uniform: [0.5, 2.0]}
  disturbance.frequency: {uniform: [0.5, 10.0]}
  disturbance.amplitude: {uniform: [0.002, 0.01]}
success:
  final_error_rad: {max: 1.0e-3}
tune:
  controller: ctc_integral
  gains:
    joint_hosm.lam: {uniform: [2.0, 100.0]}
    joint_hosm.k: {uniform: [5.0, 200.0]}
    joint_hosm.integral_pole: {loguniform: [0.5, 100.0]}
  objective: success_lower_bound
  constraints:
    torque_tv: {p95: {max: 500.0}}
  trials: 24
  sampler: tpe
  heldout: {seed: 2, samples: 100}
