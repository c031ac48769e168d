# Object-space CTC: the poles (no robust term).
# One of the Allegro hand's object-space tuning study's two laws (hosm, ctc),
# on the Barrett studies' budget (24 trials x 12 draws), the draws and bounds
# of sweeps/allegro_manipulation_robustness.yaml (its preset's sphere lifted
# 5 mm and rolled 0.2 rad; object mass kg, contact modulus Pa, the hand's
# link-mass error and the object's believed mass, x true), the poles' ranges
# of sweeps/tune/manipulate_*.yaml.
# Held out: the preset's gains and best.yaml on 100 fresh draws (seed 2).
experiment: manipulate
config: allegro
samples: 12
seed: 1
parameters:
  object.mass: {uniform: [0.02, 0.1]}
  object.hydroelastic_modulus: {loguniform: [3.0e+5, 3.0e+6]}
  uncertainty.mass_scale: {normal: [1.3, 0.2], clip: [0.8, 2.0]}
  manipulation.object_mass_scale: {uniform: [0.8, 1.5]}
success:
  pos_final_mm: {max: 1.0}
  ori_final_rad: {max: 0.01}
  object_dropped: {equals: false}
tune:
  controller: ctc
  gains:
    manipulation.lam: {loguniform: [2.0, 160.0]}
    manipulation.k: {loguniform: [5.0, 800.0]}
  objective: success_lower_bound
  trials: 24
  sampler: tpe
  heldout: {seed: 2, samples: 100}
