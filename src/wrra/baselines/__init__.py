"""wrra.baselines."""
