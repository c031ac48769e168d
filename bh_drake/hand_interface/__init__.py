"""The hand interface, below every builder that asks a hand: ``base.Hand``
(its model, driver, grasp planner and experiments, each job a module here),
the LCM drivers' shared rules (``driver_rules``) and the table of hands
(``table``: ``hand``, ``hand_of``). The hands themselves are bh_drake.hands,
above; a hand's module imports the interface as bh_drake.hands.base."""
