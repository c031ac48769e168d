# The paper's numbers (Section III), read in bh_drake's units:
# joint HOSM lambda = 0.04, K = 18 (1/s), alpha = 1.8 (rad/s^2, scaled by M(q));
# impedance M_I = 23 kg, B_I = 70 N s/m, K_I = 450 N/m per contact normal;
# AFIM k_p(0) = 1.4 and k_d(0) = 0.041 s (times 1/k_est), w_p = 0.02, w_d = 0.001 s.
# The six adaptation gains the paper leaves out keep the tuned defaults.
preset: paper
duration: 3.0
joint_hosm: {variant: super_twisting, lam: 0.04, k: 18.0, alpha: 1.8}
impedance: {mass: 23.0, damping: 70.0, stiffness: 450.0}
afim: {kp0: 1.4, kd0: 0.041, wp: 0.02, wd: 0.001}
