"""Reading and writing OMICS location facts in KnowRob's RDF layout.

A fact is a resource typed ``knowrob:OmicsLocations`` with one ``knowrob:subject``
(an object class) and one ``knowrob:object`` (a room class), under either KnowRob IRI,
as in KnowRob's ``knowrob_omics/rdf/locations.rdf``::

    <rdf:Description rdf:about="http://ias.cs.tum.edu/kb/knowrob.owl#OmicsLocations-1">
        <ns1:object rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#Kitchen"/>
        <ns1:subject rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#Refrigerator"/>
        <rdf:type rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#OmicsLocations"/>
    </rdf:Description>

Files are merged into one RDF graph before facts are read, so loading a file twice
changes nothing (a graph is a set of triples) and an entry is counted once.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.parsers.expat import ExpatError
from xml.sax.saxutils import quoteattr

from wrra.errors import KnowledgeBaseError
from wrra.files import atomic_write_text
from wrra.kb.names import KNOWROB_NAMESPACES, KNOWROB_OLD, local_name
from wrra.kb.xmlguard import UnsafeXMLError, check_rdf_xml

__all__ = ["Fact", "LoadedFiles", "read_files", "write_facts"]

#: What each accepted suffix is parsed as; any other suffix is read as RDF/XML.
_FORMATS = {
    ".rdf": "xml",
    ".owl": "xml",
    ".xml": "xml",
    ".ttl": "turtle",
    ".turtle": "turtle",
    ".nt": "nt",
    ".n3": "n3",
}
#: Formats refused by name: JSON-LD fetches remote and ``file://`` contexts.
_REFUSED = {".jsonld": "JSON-LD", ".json": "JSON-LD"}
_FORMAT_NAMES = {"xml": "RDF/XML", "turtle": "Turtle", "nt": "N-Triples", "n3": "N3"}
_DIGITS = re.compile(r"(\d+)")


@dataclass(frozen=True, slots=True)
class Fact:
    """One OMICS location entry: ``subject`` (object class) seen in ``room``."""

    entry: str
    subject: str
    room: str


@dataclass(frozen=True, slots=True)
class LoadedFiles:
    """What a set of files holds: the merged graph, its facts and subclass pairs.

    ``facts`` are in listing order: by the first file that types the entry, then by
    the entry's IRI with digit runs compared as numbers (``-2`` before ``-10``).
    """

    graph: object  # rdflib.Graph; typed loosely so this module imports rdflib lazily
    facts: tuple[Fact, ...]
    subclass_of: tuple[tuple[str, str], ...]


def _natural_key(text: str) -> tuple[object, ...]:
    return tuple(int(p) if p.isdigit() else p for p in _DIGITS.split(text))


def _format_of(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix in _REFUSED:
        raise KnowledgeBaseError(
            f"{path}: {_REFUSED[suffix]} is not accepted (it can read other files and URLs); "
            "give RDF/XML (.rdf, .owl, .xml) or Turtle (.ttl)"
        )
    return _FORMATS.get(suffix, "xml")


def _parse(path: Path):
    """One file as an ``rdflib.Graph``; nothing outside the file is read."""
    import rdflib

    if not path.is_file():
        what = "is a folder, not a file" if path.is_dir() else "does not exist"
        raise KnowledgeBaseError(f"{path}: knowledge-base file {what}")
    fmt = _format_of(path)
    name = _FORMAT_NAMES[fmt]
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise KnowledgeBaseError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    if fmt == "xml":
        try:
            check_rdf_xml(data)
        except UnsafeXMLError as exc:
            raise KnowledgeBaseError(f"{path}: refused RDF/XML: {exc}") from None
        except (ExpatError, LookupError) as exc:  # LookupError: an unknown encoding
            raise KnowledgeBaseError(f"{path}: malformed RDF ({name}): {exc}") from None
    graph = rdflib.Graph()
    try:
        # From the bytes already checked, with the file's IRI as base for relative IRIs.
        graph.parse(data=data, format=fmt, publicID=path.resolve().as_uri())
    except Exception as exc:  # rdflib raises parser-specific types (SAX, BadSyntax, ...)
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise KnowledgeBaseError(f"{path}: malformed RDF ({name}): {detail}") from exc
    return graph


def read_files(paths: Sequence[str | os.PathLike[str]]) -> LoadedFiles:
    """Parse RDF files (format from the suffix) and read their OMICS facts.

    RDF/XML is checked by :func:`wrra.kb.xmlguard.check_rdf_xml` before rdflib
    parses it; JSON-LD is refused (its contexts would be fetched).

    Raises:
        KnowledgeBaseError: a file is missing, malformed or refused, or an entry
            lacks (or repeats) its subject or object; the message names the file and
            entry.
    """
    import rdflib
    from rdflib.namespace import RDF, RDFS

    if not paths:
        raise ValueError("at least one knowledge-base file is needed")
    files = [Path(p) for p in paths]
    graphs = [_parse(p) for p in files]
    merged = rdflib.Graph()
    for graph in graphs:
        merged += graph
    merged.bind("knowrob", KNOWROB_OLD)

    types = [rdflib.URIRef(ns + "OmicsLocations") for ns in KNOWROB_NAMESPACES]
    subject_preds = [rdflib.URIRef(ns + "subject") for ns in KNOWROB_NAMESPACES]
    object_preds = [rdflib.URIRef(ns + "object") for ns in KNOWROB_NAMESPACES]

    def first_file(entry: rdflib.term.Node) -> int:
        for i, graph in enumerate(graphs):
            if any((entry, RDF.type, t) in graph for t in types):
                return i
        return len(graphs)  # pragma: no cover - every entry is typed in some file

    def one_value(entry: rdflib.term.Node, preds: list[rdflib.URIRef], role: str) -> str:
        values = sorted({o for p in preds for o in merged.objects(entry, p)}, key=str)
        problem = None
        if not values:
            problem = f"has no knowrob:{role}"
        elif len(values) > 1:
            listed = ", ".join(str(v) for v in values)
            problem = f"has {len(values)} knowrob:{role} values ({listed})"
        elif not isinstance(values[0], rdflib.URIRef) or not local_name(values[0]):
            problem = f"has knowrob:{role} {str(values[0])!r}, which is not a class IRI"
        if problem is not None:
            where = ", ".join(
                str(f) for f, g in zip(files, graphs, strict=True) if (entry, None, None) in g
            )
            raise KnowledgeBaseError(f"{where}: OMICS entry {entry} {problem}")
        return local_name(values[0])

    entries = {e for t in types for e in merged.subjects(RDF.type, t)}
    keyed = sorted(((first_file(e), _natural_key(str(e)), e) for e in entries), key=lambda k: k[:2])
    facts = tuple(
        Fact(str(e), one_value(e, subject_preds, "subject"), one_value(e, object_preds, "object"))
        for _, _, e in keyed
    )
    subclass_of = tuple(
        sorted(
            {
                (local_name(s), local_name(o))
                for s, o in merged.subject_objects(RDFS.subClassOf)
                if isinstance(s, rdflib.URIRef) and isinstance(o, rdflib.URIRef)
            }
        )
    )
    return LoadedFiles(merged, facts, subclass_of)


def write_facts(
    counts: Mapping[str, Mapping[str, int]],
    path: str | os.PathLike[str],
    *,
    namespace: str = KNOWROB_OLD,
    entry_prefix: str = "OmicsLocations-",
    rooms: Iterable[str] | None = None,
) -> int:
    """Write ``{room: {object: count}}`` as OMICS entries in KnowRob's RDF/XML layout.

    One ``rdf:Description`` per observed fact, like the original database. Rooms are
    written in the order of ``rooms`` (default: the mapping's order), objects sorted.
    The file is written atomically (temporary file, then rename).

    Returns:
        The number of entries written.
    """
    order = list(counts) if rooms is None else list(rooms)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"'
        f" xmlns:ns1={quoteattr(namespace)}>",
    ]
    n = 0
    for room in order:
        for obj in sorted(counts[room]):
            count = int(counts[room][obj])
            if count < 0:
                raise ValueError(f"count of ({obj}, {room}) is negative: {count}")
            for _ in range(count):
                lines += [
                    f"<rdf:Description rdf:about={quoteattr(namespace + entry_prefix + str(n))}>",
                    f"    <ns1:object rdf:resource={quoteattr(namespace + room)}></ns1:object>",
                    f"    <ns1:subject rdf:resource={quoteattr(namespace + obj)}></ns1:subject>",
                    "    <rdf:type rdf:resource="
                    f"{quoteattr(namespace + 'OmicsLocations')}></rdf:type>",
                    "</rdf:Description>",
                ]
                n += 1
    lines.append("</rdf:RDF>")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, "\n".join(lines) + "\n")
    return n
