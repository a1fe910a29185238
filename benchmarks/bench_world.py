"""Speed of the house world: a bare pymunk step (the reference), a world tick with all
sensors at their configured rates, and whole behaviors on a preset.

    python benchmarks/bench_world.py [--preset paper] [--ticks 4000] [--behaviors 400]
        [--vector-steps 200]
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
    parser.add_argument("--vector-steps", type=int, default=200)
    args = parser.parse_args()
    rows = run_world_benchmark(
        args.preset,
        ticks=args.ticks,
        behaviors=args.behaviors,
        repeats=args.repeats,
        vector_steps=args.vector_steps,
    )
    print(f"{'case':<60} {'us/call':>10} {'ratio':>8}  (vector rows: env steps/s)")
    for row in rows:
        if "us_per_call" in row:
            cost = f"{row['us_per_call']:>10.1f}"
        elif "steps_per_s" in row:
            cost = f"{row['steps_per_s']:>6.1f}/s "
        else:  # the lockstep ceiling: a ratio only
            cost = " " * 10
        print(f"{row['case']:<60} {cost} {row['ratio']:>8.2f}")
    beh = next(r for r in rows if "behaviors_per_s" in r)
    print(
        f"\nbehaviors per second: {beh['behaviors_per_s']:.0f} "
        f"({beh['ticks_per_behavior']:.1f} ticks each; outcomes {beh['outcomes']})"
    )
    print(
        "goals: tick <= 3x bare step, behavior <= 3x its ticks' bare steps, "
        ">= 1000 behaviors/s, AsyncVectorEnv(2) >= 1.7x one env"
    )


if __name__ == "__main__":
    main()
