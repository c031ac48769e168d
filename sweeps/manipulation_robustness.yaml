# Object manipulation (lift 15 mm, roll 0.1 rad) over the object and both
# model errors: the hand's link masses (uncertainty.mass_scale, x true) and the
# object's mass and inertia as the controller believes them
# (manipulation.object_mass_scale, x true).
# Success: the object ends within 1 mm and 0.01 rad of its goal, not dropped, and
# no contact moved more than 2 mm over the object's surface through the motion
# and hold (contact_slip_mm; the grasp spec gives the bound's reason; the object's
# own motion is commanded here, so its rotation in the hand is the tracking's).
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
  contact_slip_mm: {max: 2.0}
