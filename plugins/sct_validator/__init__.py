"""sct_validator plugin (being built)."""
