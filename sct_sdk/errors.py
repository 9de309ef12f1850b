"""Errors that carry a message fit for the user: the CLI prints them and exits 2."""

from __future__ import annotations

#: how many characters of the user's input an error message quotes at most
CLIP_LIMIT = 80


def clip(text: str, limit: int = CLIP_LIMIT) -> str:
    """``text``, or its first ``limit`` characters and its length when longer
    (``aaaa... (10485760 characters)``): an error must not echo a 10 MB input."""
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


class SctError(Exception):
    """Base class of every error sct reports to the user without a traceback."""

    exit_code = 2
    #: the ``ToolError.kind`` an agent tool reports it as
    tool_kind = "internal"


class PDDLError(SctError):
    """A PDDL text that cannot be read, with the place where the problem is."""

    def __init__(self, message: str, filename: str = "<string>", line: int = 1, col: int = 1):
        self.message = message
        self.filename = filename
        self.line = line
        self.col = col
        super().__init__(str(self))

    def __str__(self) -> str:
        return f"{self.filename}:{self.line}:{self.col}: {self.message}"


class UnsupportedPDDLError(PDDLError):
    """A construct outside the supported fragment (STRIPS, typing, negation, equality, costs)."""


class PlanFormatError(SctError):
    """A plan text that cannot be read as IPC, list format or ``<FINAL>`` output."""


class UnknownComponentError(SctError, KeyError):
    """A planner, validator, ... name that no installed plugin registered."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


class ConfigError(SctError):
    """A configuration value that is missing or not allowed; names the field."""

    def __init__(self, field: str, message: str):
        self.field = field
        self.detail = message
        super().__init__(f"config field '{field}': {message}")


class PluginError(SctError):
    """A plugin that cannot be loaded or registers something inconsistent."""
