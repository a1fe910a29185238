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
    """A house layout is invalid.

    ``faults`` holds one line per fault, each starting with the JSON path of the fault
    (after the file's path when the layout was read from a file); the message is those
    lines joined by newlines.

    >>> LayoutError.of(["rooms[0].id: must not be empty", "target: missing field"]).faults
    ('rooms[0].id: must not be empty', 'target: missing field')
    >>> LayoutError("name: missing field").faults
    ('name: missing field',)
    """

    def __init__(self, message: str, faults: tuple[str, ...] | None = None) -> None:
        super().__init__(message)
        self.faults: tuple[str, ...] = tuple(faults) if faults else (message,)

    @classmethod
    def of(cls, faults: list[str] | tuple[str, ...]) -> LayoutError:
        """One error listing every fault."""
        return cls("\n".join(faults), tuple(faults))

    def __reduce__(self):
        return (type(self), (str(self), self.faults))


class ConfigError(WrraError, ValueError):
    """A configuration has an unknown field or a value out of range."""


class PolicyFormatError(WrraError, ValueError):
    """A saved policy file is malformed or of an unsupported format version."""


class CommandError(WrraError):
    """A user-facing failure of a ``wrra`` command: printed as one line, exit code 2."""
