# Grasp force control over the object and the controller's knowledge of it:
# mass (kg), contact modulus (Pa, log-uniform), friction, shape, the desired
# normal force (N) and the stiffness estimate's error (x true, log-uniform).
# Success: every finger's settled force within 0.2 N of its target, the object
# held, and held still (< 1 mm) once its support is withdrawn, and still in the
# hand from the hold on: no fingertip slid more than 2 mm over the object's
# surface (contact_slip_mm: the tip sphere's centre in the object's frame, less
# its press along the normal) and the object turned less than 2 deg against the
# palm (object_rotation_deg). Why 2 and 2: on the nominal box grasp the tips move
# 0.3-1.0 mm over the object as the force settles and the weight passes to the
# fingers, and the box turns under 0.3 deg, on either contact model; a tip sliding
# or the object rolling in the grip passes both within the hold (a cylinder
# rolling at 0.17 rad/s turns 20 deg in 2 s). They read the hand's and the
# object's motion, not the contact model's friction, so both contact models are
# judged alike (min_friction_margin_n and left_friction_cone stay as diagnostics).
# The planner picks each object's grasp (a box: two-against-one, which needs no
# friction to balance; the weight rides on friction once the pedestal is gone);
# a sample the grasp setup refuses (beyond the effort limits, say) is an error row.
experiment: grasp
controllers: [afim, imc, imc_surface]
samples: 64
seed: 1
base:
  grasp.hold_time: 2.0
parameters:
  object.mass: {uniform: [0.05, 0.3]}
  object.hydroelastic_modulus: {loguniform: [1.0e+5, 1.0e+7]}
  object.friction: {uniform: [0.4, 1.2]}
  object.shape: {choice: [box, sphere, cylinder]}
  grasp.desired_force: {uniform: [5.0, 15.0]}
  grasp.stiffness_scale: {loguniform: [0.5, 2.0]}
success:
  force_ss_error_n: {max: 0.2}
  object_dropped: {equals: false}
  support_removed_drift_mm: {max: 1.0}
  contact_slip_mm: {max: 2.0}
  object_rotation_deg: {max: 2.0}
