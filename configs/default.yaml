# Tuned default (the dataclass defaults, written out). Units in bh_drake/config.py.
preset: default
duration: 3.0
uncertainty: {mass_scale: 1.3}
disturbance: {amplitude: 0.005, frequency: 2.0}
joint_hosm: {variant: adaptive_super_twisting, lam: 20.0, k: 40.0, alpha: 3000.0}
impedance: {mass: 0.5, damping: 300.0, stiffness: 450.0}
afim: {kp0: 0.2, kd0: 0.002, wp: 0.02, wd: 0.001, alpha1: 10000.0, alpha2: 5.0,
       beta1: 0.0, beta2: 0.0, gamma1: 0.0, gamma2: 0.0, rate_filter_time: 0.005,
       integrate_above: 0.5}
