# Object-space HOSM: the poles and both robust terms.
# One of the object-space tuning study's two laws (hosm, ctc): the same budget
# (24 trials x 12 draws, the joints study's), the same draws of
# manipulation_robustness's uncertainty (object mass kg, shape, contact
# modulus Pa, the hand's link-mass error and the object's believed mass,
# x true;
# sweeps/manipulation_robustness.yaml), the same success bounds. Both search
# the object-space poles lam, k (1/s) on the same ranges, log-uniform, four
# times as wide as the 12 x 8 study's (whose best HOSM lam and CTC k sat at
# their upper ends); HOSM also its robust terms (m/s^2, rad/s^2). Both tuned
# k sit near the upper end again, among many trials that tie with every draw
# a success, their k spread far below it (docs/tuning.md gives the span): the
# tie-break's pick, not a best the range cuts off.
# Held out: the preset's gains and best.yaml on 100 fresh draws (seed 2).
experiment: manipulate
samples: 12
seed: 1
parameters:
  object.mass: {uniform: [0.05, 0.2]}
  object.shape: {choice: [box, sphere, cylinder]}
  object.hydroelastic_modulus: {loguniform: [3.0e+5, 3.0e+6]}
  uncertainty.mass_scale: {normal: [1.3, 0.2], clip: [0.8, 2.0]}
  manipulation.object_mass_scale: {uniform: [0.8, 1.5]}
success:
  pos_final_mm: {max: 1.0}
  ori_final_rad: {max: 0.01}
  object_dropped: {equals: false}
tune:
  controller: hosm
  gains:
    manipulation.lam: {loguniform: [2.0, 160.0]}
    manipulation.k: {loguniform: [5.0, 800.0]}
    manipulation.alpha: {loguniform: [100.0, 2.0e+4]}
    manipulation.alpha_rotation: {loguniform: [100.0, 5.0e+4]}
  objective: success_lower_bound
  trials: 24
  sampler: tpe
  heldout: {seed: 2, samples: 100}
