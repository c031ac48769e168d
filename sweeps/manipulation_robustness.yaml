# Object manipulation (lift 15 mm, roll 0.1 rad) over the object and both
# model errors: the hand's link masses (uncertainty.mass_scale, x true) and the
# object's mass and inertia as the controller believes them
# (manipulation.object_mass_scale, x true).
# Success: the object ends within 1 mm and 0.01 rad of its goal and is not dropped.
# No slip bound: contact_slip_mm (reported) counts the tip spheres' centres moving
# over the object, and under the commanded lift and roll the tips roll over it by
# design (3.5 mm on the nominal box, HOSM, whose tracking ends within 0.05 mm), so it
# does not tell rolling from sliding here; a grip that slides lets the object lag
# its goal or fall, which the bounds below read. (A run of 12-24 with a 2 mm slip
# bound, docs/sweeps.md, failed 52 of HOSM's 100 on it, every one tracking within
# its bounds.) The cone's margin (left_friction_cone) is a diagnostic only.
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
