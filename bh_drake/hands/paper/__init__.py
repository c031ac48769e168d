"""The paper's hand (Hasan, Vepa and Shaheed; models/barrett.sdf): the hand
(``hand.PaperHand``), its closed-form kinematics (``kinematics``, eq. 14-15),
its contact Jacobians and grasp analysis (``contacts``), its grasp planner
(``planner``), its fingertip reference and its compiled kernels' warm-up.
Nothing is imported here, so its kinematics load without the rest."""
