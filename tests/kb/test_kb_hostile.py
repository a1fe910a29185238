"""Hostile knowledge-base files: refused quickly, naming the file, reading nothing else.

Each case runs under a timeout, so a guard that stops working fails the test instead
of hanging the suite.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from kb_files import OLD, TINY_COUNTS, TINY_FACTS

from wrra.kb import KnowledgeBaseError, OmicsKB
from wrra.kb.omics import MAX_ENTRIES
from wrra.kb.xmlguard import MAX_ENTITY_CHARS, MAX_TEXT_EXPANSION, MAX_TEXT_REFERENCES

pytestmark = pytest.mark.usefixtures("no_network")

RDF_NS = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
SECRET = "secret-marker-7f3a"


def _counts(kb: OmicsKB) -> dict[str, dict[str, int]]:
    return {r: {o: kb.count(o, r) for o in kb.objects if kb.count(o, r)} for r in kb.rooms}


def _doc(dtd: str, body: str) -> str:
    return (
        f'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [\n{dtd}\n]>\n'
        f'<rdf:RDF xmlns:rdf="{RDF_NS}" xmlns:k="{OLD}">\n{body}\n</rdf:RDF>\n'
    )


def _laughs(levels: int = 10) -> str:
    decls = ['<!ENTITY lol0 "lol">']
    decls += [f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, levels + 1)]
    return "\n".join(decls)


def _refused(path: Path, *needles: str) -> str:
    with pytest.raises(KnowledgeBaseError) as info:
        OmicsKB.from_rdf(path)
    message = str(info.value)
    assert str(path) in message
    for needle in needles:
        assert needle in message
    return message


@pytest.mark.timeout(30)
@pytest.mark.parametrize(
    "body",
    [
        '<rdf:Description rdf:about="http://x/a"><k:label>&lol10;</k:label></rdf:Description>',
        '<rdf:Description rdf:about="http://x/&lol10;"/>',
    ],
    ids=["in-text", "in-attribute"],
)
def test_billion_laughs_is_refused(tmp_path, body):
    path = tmp_path / "bomb.rdf"
    path.write_text(_doc(_laughs(), body), encoding="utf-8")
    _refused(path, "refused RDF/XML", "expands to more than")


@pytest.mark.timeout(30)
def test_one_entity_just_over_the_size_limit_is_refused(tmp_path):
    path = tmp_path / "big.rdf"
    path.write_text(_doc(f'<!ENTITY big "{"x" * (MAX_ENTITY_CHARS + 1)}">', ""), encoding="utf-8")
    _refused(path, "'big'")


@pytest.mark.timeout(30)
def test_many_medium_references_in_text_are_refused(tmp_path):
    # Each entity is allowed, but together they would cost rdflib quadratic time.
    size = 4096
    count = MAX_TEXT_EXPANSION // size + 1
    path = tmp_path / "wide.rdf"
    path.write_text(
        _doc(
            f'<!ENTITY m "{"m" * size}">',
            f'<rdf:Description rdf:about="http://x/a"><k:label>{"&m;" * count}</k:label>'
            "</rdf:Description>",
        ),
        encoding="utf-8",
    )
    _refused(path, "expand to more than")


@pytest.mark.timeout(30)
def test_too_many_small_references_in_text_are_refused(tmp_path):
    path = tmp_path / "many.rdf"
    path.write_text(
        _doc(
            '<!ENTITY a "a">',
            f'<rdf:Description rdf:about="http://x/a"><k:label>{"&a;" * (MAX_TEXT_REFERENCES + 1)}'
            "</k:label></rdf:Description>",
        ),
        encoding="utf-8",
    )
    _refused(path, f"more than {MAX_TEXT_REFERENCES} entity references")


@pytest.mark.timeout(30)
def test_recursive_entities_are_refused(tmp_path):
    path = tmp_path / "loop.rdf"
    path.write_text(_doc('<!ENTITY a "x&b;">\n<!ENTITY b "&a;y">', ""), encoding="utf-8")
    _refused(path, "refers to itself")


@pytest.mark.timeout(30)
@pytest.mark.parametrize(
    ("decl", "needle"),
    [
        ('<!ENTITY leak SYSTEM "{uri}">', "external entity 'leak'"),
        ('<!ENTITY leak PUBLIC "-//x//y" "{uri}">', "external entity 'leak'"),
        ('<!ENTITY % leak SYSTEM "{uri}">', "not allowed"),
        ('<!ENTITY % leak "x">', "parameter entity 'leak'"),
        ('<!NOTATION n SYSTEM "n"><!ENTITY leak SYSTEM "{uri}" NDATA n>', "unparsed entity"),
    ],
    ids=["system", "public", "external-parameter", "parameter", "unparsed"],
)
def test_external_entities_are_never_resolved(tmp_path, decl, needle):
    secret = tmp_path / "secret.txt"
    secret.write_text(SECRET, encoding="utf-8")
    path = tmp_path / "leak.rdf"
    body = '<rdf:Description rdf:about="http://x/a"><k:label>&leak;</k:label></rdf:Description>'
    if "%" in decl:
        body = ""
    path.write_text(_doc(decl.format(uri=secret.as_uri()), body), encoding="utf-8")
    message = _refused(path, needle)
    assert SECRET not in message


@pytest.mark.timeout(30)
def test_an_external_dtd_is_not_read(tmp_path):
    # The DTD would define the entity; since it is never read, the entity is undefined.
    dtd = tmp_path / "leak.dtd"
    dtd.write_text(f'<!ENTITY leak "{SECRET}">', encoding="utf-8")
    path = tmp_path / "dtd.rdf"
    path.write_text(
        f'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF SYSTEM "{dtd.as_uri()}">\n'
        f'<rdf:RDF xmlns:rdf="{RDF_NS}" xmlns:k="{OLD}"><rdf:Description rdf:about="http://x/a">'
        "<k:label>&leak;</k:label></rdf:Description></rdf:RDF>\n",
        encoding="utf-8",
    )
    message = _refused(path)
    assert SECRET not in message


@pytest.mark.timeout(30)
def test_knowrob_style_entity_shortcuts_still_load(tmp_path):
    # As in KnowRob's OWL files: short internal entities used in attributes and text.
    entries = "\n".join(
        f'<k:OmicsLocations rdf:about="&k;OmicsLocations-{i}">'
        f'<k:subject rdf:resource="&k;{obj}"/><k:object rdf:resource="&k;{room}"/>'
        f"<rdfs:comment>&k;{obj} in &k;{room}</rdfs:comment></k:OmicsLocations>"
        for i, (room, obj) in enumerate(TINY_FACTS)
    )
    path = tmp_path / "shortcuts.owl"
    path.write_text(
        '<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [\n'
        f'  <!ENTITY k "{OLD}">\n  <!ENTITY rdfs "http://www.w3.org/2000/01/rdf-schema#">\n'
        '  <!ENTITY both "&k;Cup &rdfs;label">\n]>\n'
        f'<rdf:RDF xmlns:rdf="{RDF_NS}" xmlns:rdfs="&rdfs;" xmlns:k="&k;">\n{entries}\n'
        '<rdf:Description rdf:about="&k;Mug"><rdfs:subClassOf rdf:resource="&k;Cup"/>'
        "<rdfs:label>&both;</rdfs:label></rdf:Description>\n</rdf:RDF>\n",
        encoding="utf-8",
    )
    kb = OmicsKB.from_rdf(path)
    assert _counts(kb) == TINY_COUNTS
    assert kb.resolve("Mug").used == "Cup"
    comments = {str(o) for o in kb.graph.objects(None, None) if " in " in str(o)}
    assert f"{OLD}Cup in {OLD}Kitchen" in comments


def test_the_knowrob_locations_layout_still_loads(tiny_xml):
    # kb_files.knowrob_xml copies locations.rdf's head, with its two ENTITY shortcuts.
    assert "<!ENTITY ns1" in tiny_xml.read_text(encoding="utf-8")
    assert _counts(OmicsKB.from_rdf(tiny_xml)) == TINY_COUNTS


@pytest.mark.timeout(30)
@pytest.mark.parametrize("suffix", [".jsonld", ".json", ".JSONLD"])
def test_json_ld_is_refused_before_reading(tmp_path, suffix):
    secret = tmp_path / "context.jsonld"
    secret.write_text(json.dumps({"@context": {"k": OLD}, "note": SECRET}), encoding="utf-8")
    path = tmp_path / f"facts{suffix}"
    path.write_text(
        json.dumps(
            {
                "@context": [secret.as_uri(), "http://127.0.0.1:9/context.jsonld"],
                "@id": "k:OmicsLocations-0",
                "@type": "k:OmicsLocations",
            }
        ),
        encoding="utf-8",
    )
    message = _refused(path, "JSON-LD is not accepted", "Turtle")
    assert SECRET not in message


@pytest.mark.timeout(30)
def test_json_ld_under_an_rdf_suffix_is_only_malformed_xml(tmp_path):
    secret = tmp_path / "context.jsonld"
    secret.write_text(json.dumps({"@context": {"k": OLD}}), encoding="utf-8")
    path = tmp_path / "facts.rdf"
    path.write_text(json.dumps({"@context": secret.as_uri(), "@id": "x"}), encoding="utf-8")
    _refused(path, "malformed RDF (RDF/XML)")


def test_kb_query_refuses_the_bomb_with_one_line(tmp_path, capsys):
    from wrra.cli import main

    path = tmp_path / "bomb.rdf"
    path.write_text(_doc(_laughs(), "<k:x>&lol10;</k:x>"), encoding="utf-8")
    assert main(["kb", "query", "Cup", "--rdf", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and "refused RDF/XML" in err


@pytest.mark.parametrize("big", [2**62, 2**53 + 1])
def test_counts_past_two_to_the_53_are_refused(big):
    with pytest.raises(ValueError, match=r"Kitchen.*2\*\*53"):
        OmicsKB.from_counts({"Kitchen": {"Oven": big, "Sink": big}, "Hall": {"Mat": 1}})


def test_counts_whose_sum_would_wrap_int64_are_refused():
    # Each count fits int64 and is below the limit; their sum wraps int64.
    each = 2**62
    rooms = {f"Room{i}": {"Thing": each} for i in range(3)}
    with pytest.raises(ValueError, match="more than the"):
        OmicsKB.from_counts(rooms)


def test_counts_up_to_the_limit_give_probabilities():
    half = MAX_ENTRIES // 2
    kb = OmicsKB.from_counts({"Kitchen": {"Oven": half}, "Hall": {"Mat": half}})
    assert kb.entries == MAX_ENTRIES
    p = kb.probability_given("Oven", "Kitchen")
    assert 0.99 < p <= 1.0
    assert sum(kb.bayes_probability_given("Oven").values()) == pytest.approx(1.0)


@pytest.mark.timeout(30)
@pytest.mark.parametrize("order", ["forward", "backward"])
def test_a_deep_chain_of_entities_is_refused(tmp_path, order):
    from wrra.kb.xmlguard import MAX_ENTITY_DEPTH

    n = 50 * MAX_ENTITY_DEPTH  # deeper than Python's recursion limit if followed naively
    decls = ['<!ENTITY e0 "x">'] + [f'<!ENTITY e{i} "&e{i - 1};">' for i in range(1, n)]
    if order == "backward":  # each entity names one declared after it
        decls.reverse()
    path = tmp_path / "chain.rdf"
    path.write_text(_doc("\n".join(decls), ""), encoding="utf-8")
    _refused(path, f"nests entities deeper than {MAX_ENTITY_DEPTH}")


@pytest.mark.timeout(30)
def test_an_unknown_xml_encoding_is_a_knowledge_base_error(tmp_path) -> None:
    path = tmp_path / "odd.rdf"
    path.write_bytes(b'<?xml version="1.0" encoding="bogus"?><rdf:RDF/>')
    with pytest.raises(KnowledgeBaseError, match=r"odd\.rdf: malformed RDF.*unknown encoding"):
        OmicsKB.from_rdf(path)
