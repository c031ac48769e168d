# AFIM in the slowest, most delayed cell of the period x delay map (a 5 ms
# control period, 5 ms of delay; docs/hardware.md), where the bh8_280_lcm
# preset's gains miss F_d by more than 5%: does a search bring the claim back?
# One of two laws (afim, imc) on the same budget (12 trials x 8 draws), the same
# draws and the same bounds. The draws: the box's mass (kg) and friction, and
# the stiffness estimate's error (x true); F_d stays the preset's 1.2 N (the
# clutch's margin). Success is the map's claim, F_d within 5% and the box held,
# with the force error in N against 5% of the smallest target (0.06 N; F3's
# 2.4 N target is held to 2.5% by it). Both search the impedance filter (eq.
# 32: M_I kg, B_I N s/m, K_I N/m) on the same ranges; AFIM also its
# adaptation gains (eq. 36-37). Held out: the preset's gains and best.yaml on
# 40 fresh draws (seed 2).
experiment: grasp
config: bh8_280_lcm
samples: 8
seed: 1
base:
  loop.period: 0.005
  loop.delay: 0.005
parameters:
  object.mass: {uniform: [0.05, 0.2]}
  object.friction: {uniform: [0.6, 1.0]}
  grasp.stiffness_scale: {loguniform: [0.5, 2.0]}
success:
  force_ss_error_n: {max: 0.06}
  object_dropped: {equals: false}
tune:
  controller: afim
  gains:
    impedance.mass: {loguniform: [0.5, 20.0]}
    impedance.damping: {loguniform: [50.0, 2000.0]}
    impedance.stiffness: {loguniform: [50.0, 5000.0]}
    afim.kp0: {loguniform: [0.02, 2.0]}
    afim.alpha1: {loguniform: [1.0e+3, 1.0e+5]}
    afim.alpha2: {loguniform: [0.5, 50.0]}
  objective: success_lower_bound
  trials: 12
  sampler: tpe
  heldout: {seed: 2, samples: 40}
