"""Speed of the house world: a bare pymunk step (the reference), a world tick with all
sensors at their configured rates, and whole behaviors on a preset.

    python benchmarks/bench_world.py [--preset paper] [--ticks 4000] [--behaviors 400]
"""

from __future__ import annotations

import argparse

from wrra.envs.bench import run_world_benchmark


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="paper")
    parser.add_argument("--ticks", type=int, default=4000)
    parser.add_argument("--behaviors", type=int, default=400)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    rows = run_world_benchmark(
        args.preset, ticks=args.ticks, behaviors=args.behaviors, repeats=args.repeats
    )
    print(f"{'case':<48} {'us/call':>10} {'x bare step':>12}")
    for row in rows:
        print(f"{row['case']:<48} {row['us_per_call']:>10.1f} {row['ratio']:>12.2f}")
    beh = rows[-1]
    print(
        f"\nbehaviors per second: {beh['behaviors_per_s']:.0f} "
        f"({beh['ticks_per_behavior']:.1f} ticks each; outcomes {beh['outcomes']})"
    )
    print(f"goals: tick <= 8x bare step ({rows[1]['ratio']:.2f}x), >= 300 behaviors/s")


if __name__ == "__main__":
    main()
