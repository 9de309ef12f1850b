"""sct_cot plugin (being built)."""
