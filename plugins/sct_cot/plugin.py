"""Hook implementations of the sct_cot plugin."""
