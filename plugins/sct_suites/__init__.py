"""sct_suites plugin (being built)."""
