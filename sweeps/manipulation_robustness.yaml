# Object manipulation (lift 15 mm, roll 0.1 rad) over the object and both
# model errors: the hand's link masses (uncertainty.mass_scale, x true) and the
# object's mass and inertia as the controller believes them
# (manipulation.object_mass_scale, x true).
# Success: the object ends within 1 mm and 0.01 rad of its goal, not dropped,
# no contact force outside its friction cone (slipped).
experiment: manipulate
controllers: [hosm, ctc]
samples: 32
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
  slipped: {equals: false}
