"""Markdown tables for summaries and benchmark reports."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

__all__ = ["markdown_table"]


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    """A GitHub-flavoured markdown table; cells are ``str()``-ed and ``|`` is escaped.

    >>> print(markdown_table(["a", "b"], [[1, "x|y"]]))
    | a | b |
    |---|---|
    | 1 | x\\|y |
    """
    width = len(header)

    def line(cells: Sequence[object]) -> str:
        if len(cells) != width:
            raise ValueError(f"a row has {len(cells)} cells, the header {width}: {list(cells)!r}")
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"

    return "\n".join([line(header), "|" + "---|" * width, *(line(r) for r in rows)])
