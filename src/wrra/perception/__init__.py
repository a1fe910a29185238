"""wrra.perception."""
