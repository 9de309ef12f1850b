"""Hook implementations of the sct_search plugin."""
