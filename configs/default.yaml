# Tuned default (the dataclass defaults, written out). Units in bh_drake/config.py.
preset: default
duration: 3.0
uncertainty: {mass_scale: 1.3}
disturbance: {amplitude: 0.005, frequency: 2.0}
joint_hosm: {variant: super_twisting, lam: 20.0, k: 40.0, alpha: 3000.0}
