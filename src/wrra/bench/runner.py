"""Independent benchmark runs in parallel: in process, on local worker processes, or on Ray.

A task is a picklable value (typically a frozen dataclass naming a method, a seed and
houses) and ``fn(task)`` returns the task's :class:`~wrra.bench.schema.EpisodeRow`
list. ``fn`` and the tasks travel to worker processes by cloudpickle: a function of
an importable module by name, one of a script's ``__main__`` by value.
A task that raises is caught and reported in its :class:`TaskResult`; the other tasks
still run, and results come back in task order whatever order they finished in.

Faults cost one run only. Each local worker is a process of its own that runs one task
at a time, so a worker that dies (killed, out of memory) loses only its in-flight
task; that task is retried on a fresh worker up to ``retries`` times, and the other
workers go on. On Ray the same bound is the tasks' ``max_retries``. ``on_result`` is
called as each task finishes, so callers can save results as they come.

Tasks that need another task's output are released by ``follow_up``: called with each
result, it returns the tasks that can run now. They run before the tasks still
queued (they sit on the path the longest chain takes), on the same workers, so no
round of tasks waits for the slowest run of the round before it; their results follow
the given tasks', in the order they were released.

>>> results = run_tasks(lambda task: [], [1, 2], backend="serial", progress=False)
>>> [(r.task, r.ok, r.rows) for r in results]
[(1, True, ()), (2, True, ())]
"""

from __future__ import annotations

import contextlib
import os
import pickle
import subprocess
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

import cloudpickle

from wrra.bench.schema import EpisodeRow
from wrra.errors import ConfigError, WrraError

__all__ = [
    "BACKENDS",
    "MissingExtraError",
    "TaskResult",
    "collect_rows",
    "failures",
    "run_tasks",
]

BACKENDS: tuple[str, ...] = ("serial", "processes", "loky", "ray")
"""``"loky"`` is the former name of ``"processes"`` and means the same."""
#: How often a task whose worker died is run again on a fresh worker.
DEFAULT_RETRIES = 2

TaskFn = Callable[[Any], Iterable[EpisodeRow]]


class MissingExtraError(WrraError, ImportError):
    """An optional dependency is not installed; the message names the extra to install."""


@dataclass(frozen=True)
class TaskResult:
    """The outcome of one task.

    Attributes:
        task: the task as given to :func:`run_tasks`.
        rows: the rows ``fn(task)`` returned (empty if it failed).
        error: ``"ExceptionType: message"`` if the task failed, else None.
        traceback: the formatted traceback of a failure, else None.
        wall_time: seconds the task ran, measured where it ran.
        attempts: how many times it was started (> 1 after a lost worker).
        cpu_time: CPU seconds of the process that ran it, over the same span: on a
            machine that others share it is the task's own cost, its wall time is not.
    """

    task: Any
    rows: tuple[EpisodeRow, ...]
    error: str | None = None
    traceback: str | None = None
    wall_time: float = 0.0
    attempts: int = 1
    cpu_time: float = 0.0

    @property
    def ok(self) -> bool:
        return self.error is None

    def describe(self) -> str:
        """One line: the task and its error, or how many rows it produced."""
        if self.ok:
            return f"{self.task!r}: {len(self.rows)} rows in {self.wall_time:.1f} s"
        return f"{self.task!r} failed: {self.error}"


def collect_rows(results: Iterable[TaskResult]) -> list[EpisodeRow]:
    """The rows of every successful task, in task order."""
    return [row for result in results if result.ok for row in result.rows]


def failures(results: Iterable[TaskResult]) -> list[TaskResult]:
    """The failed tasks' results, in task order."""
    return [result for result in results if not result.ok]


# (index, rows, error, traceback, wall seconds, CPU seconds); a plain tuple pickles
# cheaply back.
_Outcome = tuple[int, tuple[EpisodeRow, ...], str | None, str | None, float, float]


def _execute(fn: TaskFn, index: int, task: Any) -> _Outcome:
    """Run one task in a worker, turning any exception into an error text."""
    start = time.perf_counter()
    cpu = time.process_time()
    try:
        rows = tuple(fn(task))
        for i, row in enumerate(rows):
            if not isinstance(row, EpisodeRow):
                raise TypeError(
                    f"{getattr(fn, '__name__', fn)!r} returned a {type(row).__name__} "
                    f"at position {i}, not an EpisodeRow"
                )
    except (Exception, SystemExit) as exc:
        error = f"{type(exc).__name__}: {exc}"
        tb = traceback.format_exc()
        return index, (), error, tb, time.perf_counter() - start, time.process_time() - cpu
    return index, rows, None, None, time.perf_counter() - start, time.process_time() - cpu


def run_tasks(
    fn: TaskFn,
    tasks: Sequence[Any],
    jobs: int = 1,
    backend: str = "processes",
    progress: bool = True,
    address: str | None = None,
    description: str = "runs",
    retries: int = DEFAULT_RETRIES,
    on_result: Callable[[TaskResult], None] | None = None,
    follow_up: Callable[[TaskResult], Iterable[Any]] | None = None,
) -> list[TaskResult]:
    """Run ``fn`` on every task and return one :class:`TaskResult` per task, in order.

    Args:
        fn: a function ``fn(task) -> list[EpisodeRow]``.
        tasks: picklable task specifications.
        jobs: parallel workers (local cores); -1 for all cores.
        backend: ``"processes"`` (local worker processes, the default; ``"loky"`` is
            an alias), ``"ray"`` (Ray remote functions) or ``"serial"`` (in this
            process, easiest to debug).
        progress: show a progress bar of tasks done and the time left.
        address: Ray only: the cluster to connect to; else ``$RAY_ADDRESS``; else a
            local Ray with ``jobs`` CPUs, started here and shut down afterwards. If Ray
            is already initialised it is used as it is.
        description: the progress bar's label.
        retries: how often a task whose worker died is run again on a fresh one (a
            task that raises is not retried: it would raise again).
        on_result: called with each task's result as soon as it is known.
        follow_up: called with each task's result after ``on_result``; the tasks it
            returns are run next, ahead of those still queued, and their results are
            appended after the given tasks' in the order they were released.

    Raises:
        ConfigError: an unknown backend, a bad ``jobs`` or ``retries``, or an ``fn``
            or task that cannot be pickled to reach the workers (before any task runs;
            a released task that cannot be pickled is that task's error).
            A task that pickles but cannot be loaded in a worker is that task's error.
        MissingExtraError: ``backend="ray"`` without Ray installed.
    """
    if backend not in BACKENDS:
        raise ConfigError(
            f"run_tasks: backend must be one of {', '.join(BACKENDS)}, got {backend!r}"
        )
    if isinstance(jobs, bool) or not isinstance(jobs, int) or (jobs < 1 and jobs != -1):
        raise ConfigError(f"run_tasks: jobs must be a positive integer or -1, got {jobs!r}")
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise ConfigError(f"run_tasks: retries must be an integer >= 0, got {retries!r}")
    if not callable(fn):
        raise ConfigError(f"run_tasks: fn must be callable, got {fn!r}")
    tasks = list(tasks)
    if jobs == -1:
        jobs = os.cpu_count() or 1
    if not tasks:
        return []
    if backend != "serial":
        _check_picklable(fn, tasks)

    results: list[TaskResult | None] = [None] * len(tasks)
    # Indices of the tasks still to start, the next one leftmost.
    queue: deque[int] = deque(range(len(tasks)))
    with _progress_bar(len(tasks), description, progress) as bar:

        def record(outcome: _Outcome, attempts: int = 1) -> None:
            index, rows, error, tb, seconds, cpu_seconds = outcome
            result = TaskResult(tasks[index], rows, error, tb, seconds, attempts, cpu_seconds)
            results[index] = result
            bar.update(1)
            failed = sum(1 for r in results if r is not None and not r.ok)
            if failed:
                bar.set_postfix(failed=failed)
            if on_result is not None:
                on_result(result)
            if follow_up is not None:
                released = list(follow_up(result))
                start = len(tasks)
                tasks.extend(released)
                results.extend([None] * len(released))
                bar.total += len(released)
                queue.extendleft(reversed(range(start, len(tasks))))

        if backend == "serial":
            while queue:
                index = queue.popleft()
                record(_execute(fn, index, tasks[index]))
        elif backend in ("processes", "loky"):
            _run_processes(fn, tasks, queue, jobs, retries, record)
        else:
            _run_ray(fn, tasks, queue, jobs, address, retries, record)

    return results  # type: ignore[return-value]


def _check_picklable(fn: TaskFn, tasks: Sequence[Any]) -> None:
    try:
        cloudpickle.dumps(fn)
    except Exception as exc:
        raise ConfigError(
            f"run_tasks: fn cannot be sent to the workers ({type(exc).__name__}: {exc})"
        ) from None
    for i, task in enumerate(tasks):
        try:
            cloudpickle.dumps(task)
        except Exception as exc:
            raise ConfigError(
                f"run_tasks: task {i} ({task!r}) cannot be pickled: {type(exc).__name__}: {exc}"
            ) from None


class _NoBar:
    total = 0

    def update(self, n: int) -> None:
        pass

    def set_postfix(self, **kwargs: Any) -> None:
        pass

    def __enter__(self) -> _NoBar:
        return self

    def __exit__(self, *exc: object) -> None:
        pass


def _progress_bar(total: int, description: str, enabled: bool) -> Any:
    if not enabled:
        return _NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=description, unit="run", file=sys.stderr, dynamic_ncols=True)


class _Worker:
    """One worker process (:mod:`wrra.bench._worker`) and the two ends of its pipes;
    ``index`` is the task it has in flight."""

    def __init__(self) -> None:
        from_parent, to_child = os.pipe()  # (read end, write end)
        from_child, to_parent = os.pipe()
        # The workers import what this process imports, from the same paths.
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
        self.process = subprocess.Popen(
            [sys.executable, "-m", "wrra.bench._worker", str(from_parent), str(to_parent)],
            pass_fds=(from_parent, to_parent),
            env=env,
        )
        os.close(from_parent)
        os.close(to_parent)
        self.jobs = Connection(to_child, readable=False)
        self.outcomes = Connection(from_child, writable=False)
        self.index: int | None = None

    def send(self, index: int, fn: TaskFn, task: Any) -> None:
        # cloudpickle sends functions of a script's __main__ by value, others by name.
        payload = cloudpickle.dumps((fn, task))
        self.jobs.send_bytes(pickle.dumps((index, payload)))
        self.index = index

    def stop(self, kill: bool = False) -> None:
        if not kill:
            with contextlib.suppress(OSError):
                self.jobs.send_bytes(b"")
        try:
            self.process.wait(timeout=0 if kill else 5)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.jobs.close()
        self.outcomes.close()


def _run_processes(
    fn: TaskFn,
    tasks: list[Any],
    queue: deque[int],
    jobs: int,
    retries: int,
    record: Callable[..., None],
) -> None:
    attempts: dict[int, int] = {}
    workers: list[_Worker] = []
    try:
        while queue or any(w.index is not None for w in workers):
            while queue and sum(w.index is not None for w in workers) < jobs:
                idle = next((w for w in workers if w.index is None), None)
                if idle is None:
                    idle = _Worker()
                    workers.append(idle)
                index = queue.popleft()
                attempts[index] = attempts.get(index, 0) + 1
                try:
                    idle.send(index, fn, tasks[index])
                except Exception as exc:  # a released task that cannot be pickled
                    idle.index = None
                    error = f"{type(exc).__name__}: the task cannot be sent to a worker: {exc}"
                    record((index, (), error, traceback.format_exc(), 0.0, 0.0))
            busy = {w.outcomes: w for w in workers if w.index is not None}
            if not busy:
                continue  # every task just released failed to be sent
            for conn in wait(list(busy)):
                worker = busy[conn]
                index = worker.index
                try:
                    outcome = conn.recv()
                except (EOFError, OSError):
                    # The worker died with this task in flight: only this task is lost.
                    outcome = None
                if outcome is not None:
                    worker.index = None
                    record(outcome, attempts[index])
                    continue
                workers.remove(worker)
                worker.stop(kill=True)
                if attempts[index] <= retries:
                    queue.appendleft(index)
                else:
                    error = (
                        f"WorkerLost: the worker running it died (exit code "
                        f"{worker.process.returncode}) {attempts[index]} time(s)"
                    )
                    record((index, (), error, None, 0.0, 0.0), attempts[index])
    finally:
        for worker in workers:
            worker.stop(kill=worker.index is not None)


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise MissingExtraError(
            "backend='ray' needs Ray: install the ray extra with pip install 'wrra[ray]'"
        ) from None
    return ray


def _run_ray(
    fn: TaskFn,
    tasks: list[Any],
    queue: deque[int],
    jobs: int,
    address: str | None,
    retries: int,
    record: Callable[..., None],
) -> None:
    ray = _import_ray()
    started = False
    if not ray.is_initialized():
        address = address or os.environ.get("RAY_ADDRESS") or None
        if address:
            ray.init(address=address)
        else:
            # Local workers get the driver's import path, as the local workers do, so a
            # task function importable here is importable there.
            path = os.pathsep.join(p for p in sys.path if p)
            ray.init(
                num_cpus=jobs,
                include_dashboard=False,
                runtime_env={"env_vars": {"PYTHONPATH": path}},
            )
        started = True
    try:
        # max_retries: Ray reruns a task whose worker died, on another worker.
        remote = ray.remote(num_cpus=1, max_retries=retries)(_execute)
        index_of: dict[Any, int] = {}
        pending: list[Any] = []
        while queue or pending:
            # Ray schedules what it is given; released tasks join as they come.
            while queue:
                index = queue.popleft()
                try:
                    ref = remote.remote(fn, index, tasks[index])
                except Exception as exc:  # a released task that cannot be pickled
                    error = f"{type(exc).__name__}: the task cannot be sent to a worker: {exc}"
                    record((index, (), error, traceback.format_exc(), 0.0, 0.0))
                    continue
                index_of[ref] = index
                pending.append(ref)
            if not pending:
                continue  # every task just released failed to be sent
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                try:
                    outcome = ray.get(ref)
                except Exception as exc:  # the worker died or could not import fn
                    # Ray's message embeds the remote traceback; its last line is the cause.
                    lines = [line for line in str(exc).splitlines() if line.strip()]
                    error = f"{type(exc).__name__}: {lines[-1].strip() if lines else ''}"
                    outcome = (index_of[ref], (), error, traceback.format_exc(), 0.0, 0.0)
                record(outcome)
    finally:
        if started:
            ray.shutdown()
