"""Cost of the benchmark harness, as ratios against references measured in the same run.

    python benchmarks/bench_harness.py [--rows 50000] [--tasks 8] [--task-seconds 0.5]

1. Result files and summary: writing, reading (with validation) and summarising
   ``--rows`` rows, against plain ``csv.writer`` + ``json.dumps`` of the same dicts.
2. Runner: ``--tasks`` CPU-bound tasks of about ``--task-seconds`` each, run by
   ``run_tasks`` on each backend, against calling the function in a plain loop.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wrra.bench import (
    EpisodeRow,
    plot_curves,
    read_rows,
    run_tasks,
    summarize,
    write_results,
    write_summary_md,
)


@dataclass(frozen=True)
class Busy:
    seed: int
    seconds: float


def busy(task: Busy) -> list[EpisodeRow]:
    """Spin the CPU for about ``task.seconds``, standing in for an agent's run."""
    end = time.perf_counter() + task.seconds
    x = 0.0
    while time.perf_counter() < end:
        x += float(np.sqrt(np.arange(200.0)).sum())
    return []


def make_rows(n: int) -> list[EpisodeRow]:
    rng = np.random.default_rng(0)
    methods, seeds, episodes = 5, 5, max(1, n // 25)
    rows = []
    for m in range(methods):
        for s in range(seeds):
            total = 0
            for e in range(episodes):
                b = int(rng.integers(1, 20))
                total += b
                ok = bool(rng.random() < min(1.0, 0.1 + e / episodes))
                rows.append(
                    EpisodeRow(
                        f"m{m}",
                        s,
                        "eval-0",
                        e,
                        ok,
                        b,
                        40 * b,
                        1.5 * b,
                        9.0,
                        9.0 / max(1.5 * b, 9.0) if ok else 0.0,
                        float(ok),
                        total,
                        "target",
                        0.01,
                    )
                )
    return rows


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=50_000)
    ap.add_argument("--tasks", type=int, default=8)
    ap.add_argument("--task-seconds", type=float, default=0.5)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--no-ray", action="store_true")
    args = ap.parse_args()

    rows = make_rows(args.rows)
    out = Path(tempfile.mkdtemp())

    def plain() -> None:
        dicts = [r.to_dict() for r in rows]
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(dicts[0])
        w.writerows(d.values() for d in dicts)
        (out / "plain.csv").write_text(buf.getvalue())
        (out / "plain.json").write_text(json.dumps(dicts))

    reference = timed(plain)
    table = [("plain csv + json dump (reference)", reference)]
    table.append(("write_results (csv + json, atomic)", timed(lambda: write_results(rows, out))))
    table.append(("read_rows csv (validated)", timed(lambda: read_rows(out / "results.csv"))))
    table.append(("read_rows json (validated)", timed(lambda: read_rows(out / "results.json"))))
    summaries = []
    pairs = {"m1": "m0"}
    table.append(("summarize", timed(lambda: summaries.extend(summarize(rows, baselines=pairs)))))
    table.append(("write_summary_md", timed(lambda: write_summary_md(summaries, out / "s.md"))))
    table.append(("plot_curves (success, spl)", timed(lambda: plot_curves(rows, out / "c.png"))))
    print(f"\nresult files, {len(rows)} rows (ratio = time / reference)")
    print(f"{'step':<38} {'seconds':>8} {'µs/row':>8} {'ratio':>7}")
    for name, t in table:
        print(f"{name:<38} {t:8.3f} {1e6 * t / len(rows):8.1f} {t / reference:7.2f}")

    tasks = [Busy(i, args.task_seconds) for i in range(args.tasks)]
    direct = timed(lambda: [busy(t) for t in tasks])
    runs = [("plain loop (reference)", direct)]
    runs.append(
        (
            "run_tasks serial",
            timed(lambda: run_tasks(busy, tasks, backend="serial", progress=False)),
        )
    )
    runs.append(
        (
            f"run_tasks loky, {args.jobs} jobs",
            timed(lambda: run_tasks(busy, tasks, jobs=args.jobs, backend="loky", progress=False)),
        )
    )
    if not args.no_ray:
        runs.append(
            (
                f"run_tasks ray (local, {args.jobs} cpus, incl. start-up)",
                timed(
                    lambda: run_tasks(busy, tasks, jobs=args.jobs, backend="ray", progress=False)
                ),
            )
        )
    print(f"\nrunner, {args.tasks} tasks of {args.task_seconds} s (ratio = time / reference)")
    print(f"{'backend':<44} {'seconds':>8} {'ratio':>7}")
    for name, t in runs:
        print(f"{name:<44} {t:8.2f} {t / direct:7.2f}")


if __name__ == "__main__":
    main()
