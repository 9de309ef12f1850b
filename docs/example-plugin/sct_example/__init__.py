"""sct-example: a breadth-first planner, a JSON plan format, a CoT writer and the ``sct bfs`` command for sct."""

__version__ = "0.1.0"
