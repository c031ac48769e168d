# The Wonik Allegro hand (v4, right; models/allegro.sdf): the default config on
# it, with joint targets inside its limits. Every target of a role goes to every
# joint of that role (docs/hands.md): the spread to each finger's abduction
# [-0.47, 0.47] rad and to the thumb's rotation [0.263, 1.396] rad, the proximal
# to the two middle joints of each finger, the distal to the last. It runs the
# joints, grasp and manipulate experiments. Units in bh_drake/config.py.
preset: allegro
hand:
  model: allegro
joints:
  target: [0.3, 0.6, 0.4]
# The grasp: a sphere the four tips reach around (its size the hand's, as an empty
# object.size is for every shape: hands/allegro/grasp.py OBJECT_SIZES), light
# enough for its 0.7 N m motors, a grip of 1 N a tip; no object-space hold on
# the pedestal (the grip chain alone holds it).
object: {shape: sphere, mass: 0.05}
grasp: {desired_force: 1.0, hold_controller: none}
# The manipulate motion, within its grasp's reach: the thumb's two base joints
# reach their limits a few mm up (bh-drake refuses a lift beyond them, naming
# manipulation.lift and the largest it reaches), so 5 mm and 0.2 rad about W x.
manipulation: {lift: 0.005, roll: 0.2}
