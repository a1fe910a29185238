"""Exceptions raised by wrra. Each names what was wrong and where."""

from __future__ import annotations


class WrraError(Exception):
    """Base class of wrra's own errors."""


class KnowledgeBaseError(WrraError):
    """A knowledge-base file is missing, malformed or holds an incomplete entry."""


class UnknownConceptError(WrraError, KeyError):
    """A concept (object or room class) that the knowledge base does not know."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class LayoutError(WrraError, ValueError):
    """A house layout is invalid; the message starts with the JSON path of the fault."""


class ConfigError(WrraError, ValueError):
    """A configuration has an unknown field or a value out of range."""


class PolicyFormatError(WrraError, ValueError):
    """A saved policy file is malformed or of an unsupported format version."""


class CommandError(WrraError):
    """A user-facing failure of a ``wrra`` command: printed as one line, exit code 2."""
