# The Allegro hand's object manipulation (the allegro preset: its sphere lifted
# 5 mm and rolled 0.2 rad about W x in its four tips) over the object and both
# model errors: the hand's link masses (uncertainty.mass_scale, x true) and the
# object's mass and inertia as the controller believes them
# (manipulation.object_mass_scale, x true); the ranges of the Barrett study
# (sweeps/manipulation_robustness.yaml), the masses scaled to the Allegro's
# grip as in sweeps/allegro_grasp_robustness.yaml.
# Success: the Barrett study's bounds and reasons: within 1 mm and 0.01 rad of
# its goal at the end, and not dropped.
experiment: manipulate
config: allegro
controllers: [hosm, ctc]
samples: 100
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
