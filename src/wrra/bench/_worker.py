"""A local benchmark worker: ``python -m wrra.bench._worker IN_FD OUT_FD``.

It reads ``(fn, index, task)`` jobs from one pipe and sends each outcome back on the
other until it reads ``None`` or the pipe closes. Started as a fresh interpreter by
:mod:`wrra.bench.runner`, it never re-runs the caller's main script (as
``multiprocessing``'s spawn would), and the task's own prints cannot garble the pipe.
"""

from __future__ import annotations

import sys
from multiprocessing.connection import Connection

from wrra.bench.runner import _execute


def main(argv: list[str]) -> None:
    jobs = Connection(int(argv[0]), writable=False)
    outcomes = Connection(int(argv[1]), readable=False)
    while True:
        try:
            job = jobs.recv()
        except EOFError:
            return
        if job is None:
            return
        fn, index, task = job
        outcomes.send(_execute(fn, index, task))


if __name__ == "__main__":
    main(sys.argv[1:])
