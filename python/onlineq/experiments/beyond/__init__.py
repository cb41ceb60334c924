"""The studies of what the paper left open: `calibration`, `replay_targets`, `replay_updates`,
`robustness`, `replay_momentum`, `continuing_world`, `tabular_rules`, `modern_rules`,
`dqn_baseline`. Registered by `onlineq.experiments`, in report order."""
