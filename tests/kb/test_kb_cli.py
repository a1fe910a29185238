"""``wrra kb query``: the paper's listing, JSON output and one-line errors."""

from __future__ import annotations

import json

import pytest
from kb_files import TINY_FACTS, knowrob_xml

from wrra.cli import main

PAPER_LISTING = """\
Room = 'knowrob.owl#Kitchen'
Pr = 0.1031101853182014 ;
Room = 'knowrob.owl#DiningRoom'
Pr = 0.12185749173969258 ;
Room = 'knowrob.owl#BedRoom'
Pr = 0.12185749173969258 ;
Room = 'knowrob.owl#LivingRoom'
Pr = 0.3655724752190777 ;
Room = 'knowrob.owl#Hallway'
Pr = 0.14893693434851316 ;
Room = 'knowrob.owl#BathRoom'
Pr = 0.1386654216348226 ;
"""


def test_query_prints_the_papers_listing(capsys):
    assert main(["kb", "query", "Sofa", "Armchair"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].startswith("?- bayes_probability_given(") and "'Sofa'" in lines[0]
    assert "\n".join(lines[1:13]) + "\n" == PAPER_LISTING
    assert "'Armchair'" in lines[14]
    assert lines[-1] == "most likely room: LivingRoom"
    assert "P(Room | Sofa, Armchair)" in out


def test_query_json(capsys):
    assert main(["kb", "query", "Oven", "Freezer", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["most_likely_room"] == "Kitchen"
    assert [o["object"] for o in result["objects"]] == ["Oven", "Freezer"]
    assert sum(result["posterior"].values()) == pytest.approx(1.0, abs=1e-12)


def test_query_reports_backoff(capsys):
    assert main(["kb", "query", "Recliner", "--json"]) == 0
    (item,) = json.loads(capsys.readouterr().out)["objects"]
    assert item == {**item, "object": "Recliner", "used": "Armchair", "backed_off": True}


def test_query_own_file_and_lambda(tmp_path, capsys):
    path = tmp_path / "tiny.rdf"
    path.write_text(knowrob_xml(TINY_FACTS), encoding="utf-8")
    assert main(["kb", "query", "Cup", "--rdf", str(path), "--lam", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    # λ = 1: P̂(Cup|K) = 3/6, P̂(Cup|D) = 1/5 -> 5/7 for Kitchen
    assert result["objects"][0]["probabilities"]["Kitchen"] == pytest.approx(5 / 7, abs=1e-15)
    assert list(result["posterior"]) == ["Kitchen", "DiningRoom"]


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["kb", "query", "Spaceship"], "Spaceship"),
        (["kb", "query", "Stool"], "Stool"),
        (["kb", "query", "Sofa", "--rdf", "/no/such/file.rdf"], "file.rdf"),
        (["kb", "query", "Sofa", "--lam", "0"], "lam"),
    ],
)
def test_errors_are_one_line_with_exit_code_2(capsys, argv, needle):
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    err = captured.err.strip()
    assert len(err.splitlines()) == 1 and needle in err and "Traceback" not in err


def test_malformed_file_is_an_error(tmp_path, capsys):
    path = tmp_path / "bad.rdf"
    path.write_text("<rdf:RDF", encoding="utf-8")
    assert main(["kb", "query", "Sofa", "--rdf", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bad.rdf" in err


def test_kb_needs_a_subcommand(capsys):
    with pytest.raises(SystemExit) as info:
        main(["kb"])
    assert info.value.code == 2
