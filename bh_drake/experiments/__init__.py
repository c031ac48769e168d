"""The paper's experiments: each ``run_*`` builds, simulates, measures and writes."""
