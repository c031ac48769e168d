# Fast preset for sweeps: the default preset with point contact in place of
# hydroelastic. The object's point stiffness is the hydroelastic tip contact's
# dF/d(delta) at F_d (bh_drake.plant.point_stiffness), so both models are equally
# stiff where the grasp regulates the force; the step stays 1 ms (the contact
# time-constant check refuses stiff objects at 2 ms). Its agreement with the
# default contact model is measured, not assumed: README, Performance.
preset: fast
plant: {contact_model: point}
