"""wrra.commands."""
