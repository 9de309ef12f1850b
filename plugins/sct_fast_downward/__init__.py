"""sct_fast_downward plugin (being built)."""
