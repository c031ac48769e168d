# Robust-term amplitude against tracking and chattering: joint_hosm.alpha
# (rad/s^2; the default adaptive HOSM's floor and starting gain) on 8 log-spaced
# values from 100 to 30000 (numpy.geomspace), each
# with random model-mass errors and disturbance frequencies. Read
# figures/success_vs_joint_hosm_alpha.png with the torque_tv and
# final_error_rad distributions: the front between chattering (torque TV)
# and accuracy per controller.
experiment: joints
controllers: [smc, hosm, hosm_fixed, hosm_qc]
samples: 4
seed: 1
parameters:
  joint_hosm.alpha: {grid: {geomspace: [100, 30000, 8]}}
  uncertainty.mass_scale: {uniform: [0.8, 1.6]}
  disturbance.frequency: {uniform: [0.5, 10]}
success:
  final_error_rad: {max: 1.0e-3}
