"""Built-in agent tools: the planner and the validator as LLM-callable functions."""
