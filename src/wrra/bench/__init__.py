"""wrra.bench."""
