"""Hook implementations of the sct_validator plugin."""
