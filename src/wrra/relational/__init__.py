"""wrra.relational."""
