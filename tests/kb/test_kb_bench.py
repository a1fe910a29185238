"""The benchmark runs and reports agreement (its timings are not asserted)."""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")


def test_benchmark_rows():
    from wrra.kb.bench import format_table, run_kb_benchmark

    rows = run_kb_benchmark(repeats=1)
    posterior = [r for r in rows if r["case"] == "posterior"]
    assert [r["objects"] for r in posterior] == [1, 4, 12]
    for r in posterior:
        assert r["max_abs_diff"] <= 1e-12
        assert r["naive_max_abs_diff"] <= 1e-12
        assert r["numpy_us"] > 0 and r["pgmpy_us"] > 0
    assert "pgmpy/numpy" in format_table(rows)
    with pytest.raises(ValueError, match="repeats"):
        run_kb_benchmark(repeats=0)
