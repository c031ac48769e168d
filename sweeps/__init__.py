"""The sweep specs (package data ``bh_drake.sweeps``): the joint studies read
joints_envelope.yaml and gain_pareto.yaml from here when installed."""
