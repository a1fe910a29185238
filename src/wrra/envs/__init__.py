"""wrra.envs."""
