"""Benchmark of the knowledge base: load time and place-inference latency.

Measured in one run: parsing the shipped knowledge (and the cached ``load()``);
``room_posterior`` for 1, 4 and 12 observed objects with the numpy engine, with the
pgmpy engine (exact inference, network built beforehand), and with a naive numpy
reference that recomputes the Lidstone table from the counts on every call. Each
latency is the best of several rounds; the ratios compare engines measured in the
same process. Goal: numpy at least 100 times faster than pgmpy, agreeing to 1e-12.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from wrra.kb.omics import OmicsKB, shipped_files
from wrra.markdown import markdown_table

__all__ = ["OBJECT_SETS", "format_table", "run_kb_benchmark"]

#: Observed objects per case: the paper's case study, then the paper's house.
OBJECT_SETS: dict[int, tuple[str, ...]] = {
    1: ("Sofa",),
    4: ("Sofa", "Armchair", "Oven", "Freezer"),
    12: (
        "PottedPlant",
        "Oven",
        "Stove",
        "Freezer",
        "Refrigerator",
        "Dishwasher",
        "Sofa",
        "Armchair",
        "Toilet",
        "Sink",
        "Bed",
        "BedsideTable",
    ),
}
_ROUNDS = 5


def _per_call(fn: Callable[[], object], calls: int, rounds: int = _ROUNDS) -> float:
    best = float("inf")
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - start) / calls)
    return best


def _naive(kb, objects: tuple[str, ...]) -> np.ndarray:
    # The reference a direct translation of the formulas would give: the Lidstone
    # table from the counts, a product over the observed columns, a normalisation.
    counts = kb.count_matrix
    lam = kb.lam
    table = (counts + lam) / (counts.sum(axis=1, keepdims=True) + lam * counts.shape[1])
    columns = [kb.object_index[o] for o in objects]
    scores = np.prod(table[:, columns], axis=1)
    return scores / scores.sum()


def run_kb_benchmark(repeats: int = 200) -> list[dict]:
    """Run the benchmark; one row per measurement.

    Args:
        repeats: Calls per round for pgmpy (numpy and the naive reference make
            50 times as many, so each round takes comparable time).

    Returns:
        ``{"case": "load", ...}`` rows with seconds, and one ``{"case":
        "posterior", "objects": k, ...}`` row per object count with per-call
        microseconds for each engine, the ratios and the largest absolute
        difference between the numpy and pgmpy posteriors.
    """
    if repeats < 1:
        raise ValueError(f"repeats must be at least 1, got {repeats}")
    rows: list[dict] = []
    files = shipped_files()
    start = time.perf_counter()
    kb = OmicsKB.from_rdf(*files)
    rows.append(
        {"case": "load", "what": "parse shipped RDF", "seconds": time.perf_counter() - start}
    )
    OmicsKB.load()
    cached = _per_call(OmicsKB.load, 1000, rounds=3)
    rows.append({"case": "load", "what": "cached load()", "seconds": cached})
    start = time.perf_counter()
    kb.room_posterior(["Sofa"], engine="pgmpy")  # builds the network and imports pgmpy
    rows.append(
        {"case": "load", "what": "pgmpy network (+ import)", "seconds": time.perf_counter() - start}
    )

    for k, objects in OBJECT_SETS.items():
        fast = kb.room_posterior(objects)
        exact = kb.room_posterior(objects, engine="pgmpy")
        naive = _naive(kb, objects)
        numpy_s = _per_call(lambda o=objects: kb.room_posterior(o), repeats * 50)
        naive_s = _per_call(lambda o=objects: _naive(kb, o), repeats * 50)
        pgmpy_s = _per_call(lambda o=objects: kb.room_posterior(o, engine="pgmpy"), repeats)
        rows.append(
            {
                "case": "posterior",
                "objects": k,
                "numpy_us": numpy_s * 1e6,
                "naive_numpy_us": naive_s * 1e6,
                "pgmpy_us": pgmpy_s * 1e6,
                "pgmpy_over_numpy": pgmpy_s / numpy_s,
                "pgmpy_over_naive": pgmpy_s / naive_s,
                "max_abs_diff": max(abs(fast[r] - exact[r]) for r in kb.rooms),
                "naive_max_abs_diff": max(
                    abs(fast[r] - float(naive[i])) for i, r in enumerate(kb.rooms)
                ),
            }
        )
    return rows


def format_table(rows: list[dict]) -> str:
    """Two markdown tables of :func:`run_kb_benchmark` rows: load times, then latencies."""
    load = markdown_table(
        ["load", "seconds"],
        [[r["what"], f"{r['seconds']:.6f}"] for r in rows if r["case"] == "load"],
    )
    posterior = markdown_table(
        [
            "objects",
            "numpy µs",
            "naive numpy µs",
            "pgmpy µs",
            "pgmpy/numpy",
            "pgmpy/naive",
            "max abs diff",
        ],
        [
            [
                r["objects"],
                f"{r['numpy_us']:.2f}",
                f"{r['naive_numpy_us']:.2f}",
                f"{r['pgmpy_us']:.1f}",
                f"{r['pgmpy_over_numpy']:.0f}x",
                f"{r['pgmpy_over_naive']:.0f}x",
                f"{r['max_abs_diff']:.1e}",
            ]
            for r in rows
            if r["case"] == "posterior"
        ],
    )
    return f"{load}\n\n{posterior}"
