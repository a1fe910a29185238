"""Benchmark the knowledge base: load time, numpy vs pgmpy place-inference latency.

Usage: ``python benchmarks/bench_kb.py [--repeats N] [--json]``. The measuring code
is ``wrra.kb.bench.run_kb_benchmark`` (also run by ``wrra bench kb``).
"""

from __future__ import annotations

import argparse
import json
import sys


def main(argv: list[str] | None = None) -> int:
    from wrra.kb.bench import format_table, run_kb_benchmark

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200, help="pgmpy calls per round (200)")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be at least 1")
    rows = run_kb_benchmark(args.repeats)
    print(json.dumps(rows, indent=2) if args.json else format_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
