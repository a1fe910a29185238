"""Concept names: KnowRob IRIs, local names and relational constants.

The knowledge base keys every class by its KnowRob *local name* (``"Sofa"``,
``"LivingRoom"``), so facts written under either KnowRob IRI merge, and users may
name a class by its local name or by its full IRI.

>>> local_name("http://knowrob.org/kb/knowrob.owl#LivingRoom")
'LivingRoom'
>>> constant_name("LivingRoom")
'livingroom'
"""

from __future__ import annotations

import re

__all__ = [
    "KNOWROB_NAMESPACES",
    "KNOWROB_NEW",
    "KNOWROB_OLD",
    "constant_name",
    "listing_name",
    "local_name",
]

#: The IRI of KnowRob's ontology as published with the OMICS package (and in the paper).
KNOWROB_OLD = "http://ias.cs.tum.edu/kb/knowrob.owl#"
#: The IRI KnowRob moved to later.
KNOWROB_NEW = "http://knowrob.org/kb/knowrob.owl#"
KNOWROB_NAMESPACES: tuple[str, ...] = (KNOWROB_OLD, KNOWROB_NEW)

_NOT_CONSTANT = re.compile(r"[^0-9a-z_]")


def local_name(term: str) -> str:
    """The local name of an IRI (after ``#``, else after the last ``/``); names pass."""
    text = str(term).strip()
    if "#" in text:
        return text.rsplit("#", 1)[1]
    if "://" in text:
        return text.rstrip("/").rsplit("/", 1)[1]
    return text


def constant_name(cls: str) -> str:
    """The lower-case relational constant of a class: ``"LivingRoom"`` → ``"livingroom"``.

    Characters other than ``[0-9a-z_]`` are dropped after lower-casing (``"Bowl-Eating"``
    → ``"bowleating"``), so the result is a valid constant of :class:`wrra.relational.Atom`.

    Raises:
        ValueError: nothing usable is left of the name.
    """
    constant = _NOT_CONSTANT.sub("", local_name(cls).lower())
    if not constant:
        raise ValueError(f"class name {cls!r} has no letters or digits for a constant")
    if constant[0].isdigit():
        constant = "_" + constant
    return constant


def listing_name(cls: str) -> str:
    """How KnowRob's query listing prints a class: ``'knowrob.owl#Kitchen'``."""
    return f"knowrob.owl#{local_name(cls)}"
