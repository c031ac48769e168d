# The paper's gains (Section III): lambda = 0.04, K = 18, alpha = 1.8, read in
# bh_drake's units (lambda, K in 1/s; alpha in rad/s^2, scaled by M(q)).
preset: paper
duration: 3.0
joint_hosm: {variant: super_twisting, lam: 0.04, k: 18.0, alpha: 1.8}
