"""Hook implementations of the sct_fast_downward plugin."""
