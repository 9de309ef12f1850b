"""The PDDL front end: normalisation for LLM-written PDDL, tarski parsing, writing, plan formats."""
