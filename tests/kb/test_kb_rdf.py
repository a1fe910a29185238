"""Loading OMICS facts: both KnowRob IRIs, both serialisations, and every bad input."""

from __future__ import annotations

from pathlib import Path

import pytest
from kb_files import NEW, OLD, TINY_COUNTS, TINY_FACTS, knowrob_xml, turtle

from wrra.kb import KnowledgeBaseError, OmicsKB, write_facts


def _counts(kb: OmicsKB) -> dict[str, dict[str, int]]:
    return {r: {o: kb.count(o, r) for o in kb.objects if kb.count(o, r)} for r in kb.rooms}


@pytest.mark.parametrize("ns", [OLD, NEW])
def test_knowrob_xml_layout_under_either_iri(tmp_path, ns):
    path = tmp_path / "locations.rdf"
    path.write_text(knowrob_xml(TINY_FACTS, ns=ns), encoding="utf-8")
    kb = OmicsKB.from_rdf(path)
    assert _counts(kb) == TINY_COUNTS
    assert kb.entries == 5
    assert kb.room_listing_order == ("Kitchen", "DiningRoom")


@pytest.mark.parametrize("ns", [OLD, NEW])
def test_turtle_under_either_iri(tmp_path, ns):
    path = tmp_path / "locations.ttl"
    path.write_text(turtle(TINY_FACTS, ns=ns), encoding="utf-8")
    assert _counts(OmicsKB.from_rdf(path)) == TINY_COUNTS


def test_typed_node_xml(tmp_path):
    # The same fact written as a typed node instead of an rdf:Description.
    path = tmp_path / "typed.owl"
    path.write_text(
        f'<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:k="{NEW}">'
        f'<k:OmicsLocations rdf:about="{NEW}e1"><k:subject rdf:resource="{NEW}Sofa"/>'
        f'<k:object rdf:resource="{NEW}LivingRoom"/></k:OmicsLocations></rdf:RDF>',
        encoding="utf-8",
    )
    kb = OmicsKB.from_rdf(path)
    assert kb.count("Sofa", "LivingRoom") == 1


def test_files_under_different_iris_merge_by_local_name(tmp_path):
    a = tmp_path / "a.rdf"
    b = tmp_path / "b.ttl"
    a.write_text(knowrob_xml(TINY_FACTS[:3], ns=OLD), encoding="utf-8")
    b.write_text(turtle(TINY_FACTS[3:], ns=NEW), encoding="utf-8")
    assert _counts(OmicsKB.from_rdf(a, b)) == TINY_COUNTS


def test_loading_a_file_twice_counts_its_entries_once(tiny_xml):
    assert OmicsKB.from_rdf(tiny_xml, tiny_xml).entries == 5


def test_graph_exposes_the_facts_for_sparql(tiny_xml):
    kb = OmicsKB.from_rdf(tiny_xml)
    rows = kb.graph.query(
        "PREFIX k: <http://ias.cs.tum.edu/kb/knowrob.owl#> "
        "SELECT ?e WHERE { ?e a k:OmicsLocations ; k:subject k:Cup }"
    )
    assert len(list(rows)) == 2


def test_graph_of_a_counts_kb_is_built_on_demand():
    kb = OmicsKB.from_counts(TINY_COUNTS)
    assert len(kb.graph) == 5 * 3


def test_write_facts_round_trip(tmp_path):
    path = tmp_path / "out" / "facts.rdf"
    n = write_facts(TINY_COUNTS, path, namespace=NEW)
    assert n == 5
    kb = OmicsKB.from_rdf(path)
    assert _counts(kb) == TINY_COUNTS
    assert kb.room_listing_order == ("Kitchen", "DiningRoom")
    assert sorted(p.name for p in path.parent.iterdir()) == ["facts.rdf"]  # no temp files


def test_write_facts_is_atomic_and_respects_the_umask(tmp_path):
    import os

    path = tmp_path / "facts.rdf"
    path.write_text("previous", encoding="utf-8")
    old = os.umask(0o027)
    try:
        write_facts(TINY_COUNTS, path)
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["facts.rdf"]
    with pytest.raises(ValueError, match="negative"):
        write_facts({"Kitchen": {"Cup": -1}}, path)
    assert OmicsKB.from_rdf(path).entries == 5  # the failed write left the file as it was


def test_missing_file(tmp_path):
    missing = tmp_path / "nope.rdf"
    with pytest.raises(KnowledgeBaseError, match=r"nope\.rdf.*does not exist"):
        OmicsKB.from_rdf(missing)


def test_folder_instead_of_file(tmp_path):
    with pytest.raises(KnowledgeBaseError, match="folder"):
        OmicsKB.from_rdf(tmp_path)


def test_malformed_xml(tmp_path):
    path = tmp_path / "broken.rdf"
    path.write_text(knowrob_xml(TINY_FACTS)[:-20], encoding="utf-8")
    with pytest.raises(KnowledgeBaseError, match=r"broken\.rdf: malformed RDF \(RDF/XML\)"):
        OmicsKB.from_rdf(path)


def test_malformed_turtle(tmp_path):
    path = tmp_path / "broken.ttl"
    path.write_text("@prefix k: <http://x#> .\nk:a k:b", encoding="utf-8")
    with pytest.raises(KnowledgeBaseError, match=r"broken\.ttl: malformed RDF \(Turtle\)"):
        OmicsKB.from_rdf(path)


@pytest.mark.parametrize("role", ["subject", "object"])
def test_entry_without_subject_or_object(tmp_path, role):
    text = knowrob_xml(TINY_FACTS)
    drop = {"subject": "ns1:subject", "object": "ns1:object"}[role]
    lines = text.splitlines(keepends=True)
    # remove that property from the third entry (OmicsLocations-2) only
    start = next(i for i, line in enumerate(lines) if "OmicsLocations-2" in line)
    j = next(i for i in range(start, len(lines)) if drop in lines[i])
    del lines[j]
    path = tmp_path / "incomplete.rdf"
    path.write_text("".join(lines), encoding="utf-8")
    with pytest.raises(KnowledgeBaseError) as info:
        OmicsKB.from_rdf(path)
    message = str(info.value)
    assert "incomplete.rdf" in message
    assert "OmicsLocations-2" in message
    assert f"no knowrob:{role}" in message


def test_conflicting_entries_across_files(tmp_path):
    a = tmp_path / "a.rdf"
    b = tmp_path / "b.rdf"
    a.write_text(knowrob_xml([("Kitchen", "Cup")]), encoding="utf-8")
    b.write_text(knowrob_xml([("Kitchen", "Mug")]), encoding="utf-8")  # same entry IRI
    with pytest.raises(KnowledgeBaseError, match=r"a\.rdf, .*b\.rdf.*2 knowrob:subject"):
        OmicsKB.from_rdf(a, b)


def test_literal_subject(tmp_path):
    path = tmp_path / "literal.ttl"
    path.write_text(
        f'@prefix k: <{NEW}> .\nk:e a k:OmicsLocations ; k:subject "Cup" ; k:object k:Kitchen .\n',
        encoding="utf-8",
    )
    with pytest.raises(KnowledgeBaseError, match="not a class IRI"):
        OmicsKB.from_rdf(path)


def test_file_without_entries(tmp_path):
    path = tmp_path / "classes.ttl"
    path.write_text(
        "@prefix k: <http://x#> .\n@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        "k:A rdfs:subClassOf k:B .\n",
        encoding="utf-8",
    )
    with pytest.raises(KnowledgeBaseError, match=r"classes\.ttl: no OmicsLocations entries"):
        OmicsKB.from_rdf(path)


def test_no_paths_and_bad_lambda(tiny_xml):
    with pytest.raises(ValueError, match="at least one file"):
        OmicsKB.from_rdf()
    with pytest.raises(ValueError, match="lam"):
        OmicsKB.from_rdf(tiny_xml, lam=0)


def test_failed_default_load_is_not_cached(tmp_path, monkeypatch, tiny_xml):
    from wrra.kb.omics import _load_shipped

    empty = tmp_path / "data"
    (empty / "omics").mkdir(parents=True)
    monkeypatch.setenv("WRRA_DATA", str(empty))
    _load_shipped.cache_clear()
    try:
        with pytest.raises(KnowledgeBaseError, match="no knowledge-base files"):
            OmicsKB.load()
        (empty / "omics" / "facts.rdf").write_text(Path(tiny_xml).read_text("utf-8"), "utf-8")
        kb = OmicsKB.load()
        assert kb.entries == 5
        assert OmicsKB.load() is kb
    finally:
        _load_shipped.cache_clear()
