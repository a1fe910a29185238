"""wrra.kb."""
