"""sct_data: problem samplers for any domain and the training-dataset builder."""
