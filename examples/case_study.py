"""The paper's case study: its hand-written abstract policy in its house.

python examples/case_study.py [--render DIR]
"""

from __future__ import annotations

import argparse

from wrra.envs.case_study import format_case_study, run_case_study


def main(argv: list[str] | None = None) -> bool:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--render", metavar="DIR", help="write one PNG per step here")
    args = parser.parse_args(argv)
    steps, success = run_case_study(render_dir=args.render)
    print(format_case_study(steps, success))
    return success


if __name__ == "__main__":
    main()
