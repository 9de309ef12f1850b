"""Hook implementations of the sct_data plugin."""
