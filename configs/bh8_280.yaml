# The real Barrett BH8-280 (4 motors, 1/3-coupled fingers, breakaway clutches,
# worm gears): the default config on it, with a grip force its clutches carry in
# the planned box and sphere grasps (bh8_grasp.max_clutch_force: 1.81 N for the
# default box, 2.78 N for the default sphere). Units in bh_drake/config.py.
preset: bh8_280
hand:
  model: bh8_280
  driver: !ClutchDriver {}    # its transmission's defaults (bh_drake/config.py)
# It has no object-space control (its 4 motors leave the grasps a 1-D manipulable
# subspace): the grip chain alone holds the object once its support is gone.
grasp: {desired_force: 1.8, hold_controller: none}
