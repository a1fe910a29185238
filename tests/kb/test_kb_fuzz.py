"""Fuzzing the knowledge-base readers: a file either loads or is refused with
:class:`KnowledgeBaseError` naming it; never a parser's traceback, a hang or a read
outside the file."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from kb_files import OLD, TINY_FACTS, knowrob_xml, turtle

from wrra.kb import KnowledgeBaseError, OmicsKB

pytestmark = pytest.mark.usefixtures("no_network")

RDF_NS = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
_NAMES = ("a", "b", "c", "k", "rdf")
_FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _load_or_refuse(data: bytes, suffix: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"fuzzed{suffix}"
        path.write_bytes(data)
        try:
            kb = OmicsKB.from_rdf(path)
        except KnowledgeBaseError as exc:
            assert str(path) in str(exc), str(exc)
        else:
            assert kb.entries > 0


def _mutate(data: bytes, edits: list[tuple[int, int, bytes]]) -> bytes:
    out = bytearray(data)
    for where, cut, insert in edits:
        at = where % (len(out) + 1)
        out[at : at + cut] = insert
    return bytes(out)


_EDITS = st.lists(
    st.tuples(
        st.integers(0, 10**6),
        st.integers(0, 8),
        st.sampled_from([b"", b"&", b"&a;", b"<", b">", b'"', b"]>", b"<!ENTITY a 'x'>"])
        | st.binary(max_size=6),
    ),
    max_size=6,
)


@pytest.mark.timeout(120)
@_FUZZ
@given(_EDITS)
def test_mutated_knowrob_xml(edits):
    _load_or_refuse(_mutate(knowrob_xml(TINY_FACTS).encode(), edits), ".rdf")


@pytest.mark.timeout(120)
@_FUZZ
@given(_EDITS)
def test_mutated_turtle(edits):
    _load_or_refuse(_mutate(turtle(TINY_FACTS).encode(), edits), ".ttl")


_ENTITY_VALUE = st.lists(
    st.sampled_from(_NAMES).map(lambda n: f"&{n};") | st.text("xyz#:/", max_size=5),
    max_size=12,
).map("".join)
_DECL = st.one_of(
    st.tuples(st.sampled_from(_NAMES), _ENTITY_VALUE).map(lambda t: f'<!ENTITY {t[0]} "{t[1]}">'),
    st.sampled_from(_NAMES).map(lambda n: f'<!ENTITY {n} SYSTEM "file:///etc/hostname">'),
    st.sampled_from(_NAMES).map(lambda n: f'<!ENTITY % {n} "x">'),
)
_USE = st.lists(st.sampled_from(_NAMES), max_size=8).map(lambda ns: "".join(f"&{n};" for n in ns))


@pytest.mark.timeout(120)
@_FUZZ
@given(st.lists(_DECL, max_size=8), _USE, _USE, st.booleans())
def test_generated_entity_documents(decls, in_text, in_attribute, with_fact):
    fact = (
        f'<k:OmicsLocations rdf:about="{OLD}e{in_attribute}"><k:subject rdf:resource="{OLD}Cup"/>'
        f'<k:object rdf:resource="{OLD}Kitchen"/><k:note>{in_text}</k:note></k:OmicsLocations>'
        if with_fact
        else f"<k:x>{in_text}</k:x>"
    )
    doc = (
        f'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [\n{chr(10).join(decls)}\n]>\n'
        f'<rdf:RDF xmlns:rdf="{RDF_NS}" xmlns:k="{OLD}">{fact}</rdf:RDF>\n'
    )
    _load_or_refuse(doc.encode(), ".rdf")


@pytest.mark.timeout(120)
@_FUZZ
@given(st.binary(max_size=300), st.sampled_from([".rdf", ".owl", ".ttl", ".nt", ".kb"]))
def test_arbitrary_bytes(data, suffix):
    _load_or_refuse(data, suffix)
