"""Fast Downward as an sct planner: the task is written to PDDL and solved by the FD driver
of the ``up-fast-downward`` wheel in a subprocess (``pip install 'sct[fd]'``)."""
