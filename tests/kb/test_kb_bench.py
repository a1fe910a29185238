"""The knowledge-base benchmark: its reference and engines agree, its report is laid out
as documented (timings are measured, never asserted)."""

from __future__ import annotations

import pytest

from wrra.kb import OmicsKB
from wrra.kb.bench import _naive, format_table, run_kb_benchmark


def test_naive_reference_matches_a_hand_computed_posterior():
    # Kitchen: Cup 2, Plate 1; DiningRoom: Plate 1, Saucer 1; λ = 0.5, V = 3.
    kb = OmicsKB.from_counts(
        {"Kitchen": {"Cup": 2, "Plate": 1}, "DiningRoom": {"Plate": 1, "Saucer": 1}}
    )
    kitchen = (2.5 / 4.5) * (1.5 / 4.5)  # P(Cup|K)·P(Plate|K)
    dining = (0.5 / 3.5) * (1.5 / 3.5)
    got = _naive(kb, ("Cup", "Plate"))
    expected = {"Kitchen": kitchen / (kitchen + dining), "DiningRoom": dining / (kitchen + dining)}
    for room, p in expected.items():
        assert got[kb.room_index[room]] == pytest.approx(p, rel=1e-12)


def test_format_table_lays_out_both_tables():
    rows = [
        {"case": "load", "what": "parse shipped RDF", "seconds": 0.25},
        {
            "case": "posterior",
            "objects": 4,
            "numpy_us": 1.5,
            "naive_numpy_us": 12.25,
            "pgmpy_us": 3000.0,
            "pgmpy_over_numpy": 2000.0,
            "pgmpy_over_naive": 244.9,
            "max_abs_diff": 2.2e-16,
        },
    ]
    assert format_table(rows) == (
        "| load | seconds |\n"
        "|---|---|\n"
        "| parse shipped RDF | 0.250000 |\n"
        "\n"
        "| objects | numpy µs | naive numpy µs | pgmpy µs | pgmpy/numpy | pgmpy/naive "
        "| max abs diff |\n"
        "|---|---|---|---|---|---|---|\n"
        "| 4 | 1.50 | 12.25 | 3000.0 | 2000x | 245x | 2.2e-16 |"
    )


def test_benchmark_engines_agree_on_every_object_set():
    pytest.importorskip("pgmpy")
    rows = run_kb_benchmark(repeats=1)
    assert [r["what"] for r in rows if r["case"] == "load"] == [
        "parse shipped RDF",
        "cached load()",
        "pgmpy network (+ import)",
    ]
    posterior = [r for r in rows if r["case"] == "posterior"]
    assert [r["objects"] for r in posterior] == [1, 4, 12]
    for r in posterior:
        assert r["max_abs_diff"] <= 1e-12
        assert r["naive_max_abs_diff"] <= 1e-12


def test_benchmark_needs_a_repeat():
    with pytest.raises(ValueError, match="repeats"):
        run_kb_benchmark(repeats=0)
