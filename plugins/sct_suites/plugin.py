"""Hook implementations of the sct_suites plugin."""
