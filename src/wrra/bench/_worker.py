"""A local benchmark worker: ``python -m wrra.bench._worker IN_FD OUT_FD``.

It reads ``(fn, index, task)`` jobs (cloudpickled) from one pipe and sends each
outcome back on the other until it reads an empty message or the pipe closes. A job
that cannot be unpickled here (e.g. its module is not importable) is a task error.
Started as a fresh interpreter by :mod:`wrra.bench.runner`, it never re-runs the
caller's main script (as ``multiprocessing``'s spawn would), and the task's own
prints cannot garble the pipe.
"""

from __future__ import annotations

import pickle
import sys
import traceback
from multiprocessing.connection import Connection

from wrra.bench.runner import _execute


def main(argv: list[str]) -> None:
    jobs = Connection(int(argv[0]), writable=False)
    outcomes = Connection(int(argv[1]), readable=False)
    while True:
        try:
            data = jobs.recv_bytes()
        except EOFError:
            return
        if not data:
            return
        index, payload = pickle.loads(data)
        try:
            fn, task = pickle.loads(payload)
        except Exception as exc:
            error = f"{type(exc).__name__}: the task cannot be loaded in a worker: {exc}"
            outcomes.send((index, (), error, traceback.format_exc(), 0.0, 0.0))
            continue
        outcomes.send(_execute(fn, index, task))


if __name__ == "__main__":
    main(sys.argv[1:])
