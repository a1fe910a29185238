"""A check of RDF/XML bytes for entity tricks, run before rdflib parses them.

KnowRob's files declare internal entities as namespace shortcuts
(``<!ENTITY owl "http://www.w3.org/2002/07/owl#">``, used as ``&owl;Thing``), so
entities cannot simply be forbidden. Instead the document is scanned once with
expat, without expanding entities in text, and refused when:

* an entity is external (``SYSTEM`` / ``PUBLIC``), unparsed, or a parameter entity:
  nothing outside the given file is ever read;
* one entity would expand (through the entities it names) to more than
  :data:`MAX_ENTITY_CHARS` characters, or names itself: the "billion laughs" bomb,
  refused from its declarations alone, before any expansion; so is a chain of
  entities deeper than :data:`MAX_ENTITY_DEPTH`;
* references in character data would add more than :data:`MAX_TEXT_EXPANSION`
  characters or number more than :data:`MAX_TEXT_REFERENCES` (rdflib joins text
  pieces one by one, so many expanded pieces cost quadratic time).

Expat's own amplification limit stays on as a second guard.

>>> check_rdf_xml(b'<!DOCTYPE r [<!ENTITY owl "http://www.w3.org/2002/07/owl#">]><r a="&owl;x"/>')
>>> check_rdf_xml(b'<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/hostname">]><r>&x;</r>')
Traceback (most recent call last):
...
wrra.kb.xmlguard.UnsafeXMLError: line 1: external entity 'x' (file:///etc/hostname) is not allowed
"""

from __future__ import annotations

import re
from xml.parsers import expat

__all__ = [
    "MAX_ENTITY_CHARS",
    "MAX_ENTITY_DEPTH",
    "MAX_TEXT_EXPANSION",
    "MAX_TEXT_REFERENCES",
    "UnsafeXMLError",
    "check_rdf_xml",
]

#: Longest replacement text of one entity, nested entities included (a namespace
#: IRI is under 100 characters).
MAX_ENTITY_CHARS = 64 * 1024
#: Deepest chain of entities naming entities (KnowRob's shortcuts nest at most once).
MAX_ENTITY_DEPTH = 32
#: Characters that entity references in character data may add, over the document.
MAX_TEXT_EXPANSION = 1024 * 1024
#: Entity references in character data, over the document.
MAX_TEXT_REFERENCES = 10_000

_REFERENCE = re.compile(r"&([^\s&;#][^\s&;]*);")


class UnsafeXMLError(ValueError):
    """The document uses entities in a way that is refused; the message says which."""


class _Scan:
    def __init__(self, parser: expat.XMLParserType) -> None:
        self._parser = parser
        self._values: dict[str, str] = {}
        self._sizes: dict[str, int] = {}
        self._depths: dict[str, int] = {}
        self._lines: dict[str, int] = {}
        self.text_expansion = 0
        self.text_references = 0

    def _refuse(self, message: str, line: int | None = None) -> None:
        line = self._parser.CurrentLineNumber if line is None else line
        raise UnsafeXMLError(f"line {line}: {message}")

    def entity_decl(self, name, is_parameter, value, base, system_id, public_id, notation) -> None:
        if value is None:
            where = system_id or public_id or "?"
            kind = "unparsed" if notation else "external"
            self._refuse(f"{kind} entity {name!r} ({where}) is not allowed")
        if is_parameter:
            self._refuse(f"parameter entity {name!r} is not allowed")
        if name not in self._values:  # XML: the first declaration wins
            self._values[name] = value
            self._lines[name] = self._parser.CurrentLineNumber

    def end_doctype(self) -> None:
        # Sized once all are declared, so that a reference to a later one is followed.
        for name in self._values:
            self._size(name, ())

    def _size(self, name: str, path: tuple[str, ...]) -> int:
        """Characters ``name`` expands to; also records how deep its references nest."""
        known = self._sizes.get(name)
        if known is not None:
            return known
        if name in path:
            chain = " -> ".join((*path, name))
            self._refuse(f"entity {name!r} refers to itself ({chain})", self._lines[name])
        if len(path) > MAX_ENTITY_DEPTH:
            first = path[0]
            message = f"entity {first!r} nests entities deeper than {MAX_ENTITY_DEPTH}"
            self._refuse(message, self._lines[first])
        value = self._values.get(name)
        if value is None:  # undeclared or predefined (&amp;): expat reports what is wrong
            return len(name) + 2
        size = len(_REFERENCE.sub("", value))
        depth = 0
        for ref in _REFERENCE.findall(value):
            if size > MAX_ENTITY_CHARS or depth > MAX_ENTITY_DEPTH:
                break
            size += self._size(ref, (*path, name))
            depth = max(depth, self._depths.get(ref, 0) + 1)
        line = self._lines[name]
        if size > MAX_ENTITY_CHARS:
            self._refuse(
                f"entity {name!r} expands to more than {MAX_ENTITY_CHARS} characters", line
            )
        if depth > MAX_ENTITY_DEPTH:
            self._refuse(f"entity {name!r} nests entities deeper than {MAX_ENTITY_DEPTH}", line)
        self._sizes[name] = size
        self._depths[name] = depth
        return size

    def default(self, data: str) -> None:
        # With a default handler set, expat passes references in text here unexpanded.
        match = _REFERENCE.fullmatch(data)
        if match is None or match[1] not in self._values:
            return
        self.text_references += 1
        self.text_expansion += self._size(match[1], ())
        if self.text_references > MAX_TEXT_REFERENCES:
            self._refuse(f"more than {MAX_TEXT_REFERENCES} entity references in text")
        if self.text_expansion > MAX_TEXT_EXPANSION:
            self._refuse(
                f"entity references in text expand to more than {MAX_TEXT_EXPANSION} characters"
            )

    def external_ref(self, context, base, system_id, public_id) -> int:
        self._refuse(f"external reference {system_id or public_id!r} is not allowed")
        return 0  # pragma: no cover - _refuse raises


def check_rdf_xml(data: bytes) -> None:
    """Refuse ``data`` if its entities read outside it or expand beyond the limits.

    Raises:
        UnsafeXMLError: an entity is external, unparsed, a parameter entity,
            recursive or too large; the message gives the line.
        xml.parsers.expat.ExpatError: the document is not well-formed XML.
    """
    parser = expat.ParserCreate()
    scan = _Scan(parser)
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    parser.EntityDeclHandler = scan.entity_decl
    parser.EndDoctypeDeclHandler = scan.end_doctype
    parser.ExternalEntityRefHandler = scan.external_ref
    parser.DefaultHandler = scan.default  # also keeps text references unexpanded
    parser.Parse(data, True)
