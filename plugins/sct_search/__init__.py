"""sct_search plugin (being built)."""
