"""Independent benchmark runs in parallel: in process, on local cores (joblib), or on Ray.

A task is a picklable value (typically a frozen dataclass naming a method, a seed and
houses) and ``fn(task)`` returns the task's :class:`~wrra.bench.results.EpisodeRow`
list. ``fn`` must be a module-level function so that worker processes can import it.
A task that raises is caught and reported in its :class:`TaskResult`; the other tasks
still run, and results come back in task order whatever order they finished in.

>>> results = run_tasks(lambda task: [], [1, 2], backend="serial", progress=False)
>>> [(r.task, r.ok, r.rows) for r in results]
[(1, True, ()), (2, True, ())]
"""

from __future__ import annotations

import os
import pickle
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from wrra.bench.results import EpisodeRow
from wrra.errors import ConfigError, WrraError

__all__ = [
    "BACKENDS",
    "MissingExtraError",
    "TaskResult",
    "collect_rows",
    "failures",
    "run_tasks",
]

BACKENDS: tuple[str, ...] = ("serial", "loky", "ray")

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
    """

    task: Any
    rows: tuple[EpisodeRow, ...]
    error: str | None = None
    traceback: str | None = None
    wall_time: float = 0.0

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


# (index, rows, error, traceback, seconds); a plain tuple pickles cheaply back.
_Outcome = tuple[int, tuple[EpisodeRow, ...], str | None, str | None, float]


def _execute(fn: TaskFn, index: int, task: Any) -> _Outcome:
    """Run one task in a worker, turning any exception into an error text."""
    start = time.perf_counter()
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
        return index, (), error, traceback.format_exc(), time.perf_counter() - start
    return index, rows, None, None, time.perf_counter() - start


def run_tasks(
    fn: TaskFn,
    tasks: Sequence[Any],
    jobs: int = 1,
    backend: str = "loky",
    progress: bool = True,
    address: str | None = None,
    description: str = "runs",
) -> list[TaskResult]:
    """Run ``fn`` on every task and return one :class:`TaskResult` per task, in order.

    Args:
        fn: a module-level function ``fn(task) -> list[EpisodeRow]``.
        tasks: picklable task specifications.
        jobs: parallel workers (local cores); -1 for all cores.
        backend: ``"loky"`` (joblib processes, the default), ``"ray"`` (Ray remote
            functions) or ``"serial"`` (in this process, easiest to debug).
        progress: show a progress bar of tasks done and the time left.
        address: Ray only: the cluster to connect to; else ``$RAY_ADDRESS``; else a
            local Ray with ``jobs`` CPUs, started here and shut down afterwards. If Ray
            is already initialised it is used as it is.
        description: the progress bar's label.

    Raises:
        ConfigError: an unknown backend, a bad ``jobs``, or an ``fn`` or task that
            cannot be pickled to reach the workers (before any task runs).
        MissingExtraError: ``backend="ray"`` without Ray installed.
    """
    if backend not in BACKENDS:
        raise ConfigError(
            f"run_tasks: backend must be one of {', '.join(BACKENDS)}, got {backend!r}"
        )
    if isinstance(jobs, bool) or not isinstance(jobs, int) or (jobs < 1 and jobs != -1):
        raise ConfigError(f"run_tasks: jobs must be a positive integer or -1, got {jobs!r}")
    if not callable(fn):
        raise ConfigError(f"run_tasks: fn must be callable, got {fn!r}")
    tasks = list(tasks)
    if jobs == -1:
        jobs = os.cpu_count() or 1
    if not tasks:
        return []
    if backend != "serial":
        _check_picklable(fn, tasks)

    outcomes: list[_Outcome | None] = [None] * len(tasks)
    with _progress_bar(len(tasks), description, progress) as bar:

        def record(outcome: _Outcome) -> None:
            outcomes[outcome[0]] = outcome
            bar.update(1)
            failed = sum(1 for o in outcomes if o is not None and o[2] is not None)
            if failed:
                bar.set_postfix(failed=failed)

        if backend == "serial":
            for i, task in enumerate(tasks):
                record(_execute(fn, i, task))
        elif backend == "loky":
            _run_loky(fn, tasks, jobs, record, outcomes)
        else:
            _run_ray(fn, tasks, jobs, address, record)

    return [
        TaskResult(task, rows, error, tb, seconds)
        for task, (_, rows, error, tb, seconds) in zip(tasks, outcomes, strict=True)  # type: ignore[misc]
    ]


def _check_picklable(fn: TaskFn, tasks: Sequence[Any]) -> None:
    try:
        pickle.dumps(fn)
    except Exception as exc:
        raise ConfigError(
            f"run_tasks: fn must be a module-level function so workers can import it "
            f"({type(exc).__name__}: {exc})"
        ) from None
    for i, task in enumerate(tasks):
        try:
            pickle.dumps(task)
        except Exception as exc:
            raise ConfigError(
                f"run_tasks: task {i} ({task!r}) cannot be pickled: {type(exc).__name__}: {exc}"
            ) from None


class _NoBar:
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


def _run_loky(
    fn: TaskFn,
    tasks: Sequence[Any],
    jobs: int,
    record: Callable[[_Outcome], None],
    outcomes: Sequence[_Outcome | None],
) -> None:
    from joblib import Parallel, delayed

    parallel = Parallel(n_jobs=jobs, backend="loky", return_as="generator_unordered")
    try:
        for outcome in parallel(delayed(_execute)(fn, i, t) for i, t in enumerate(tasks)):
            record(outcome)
    except Exception as exc:
        # A worker process died (e.g. out of memory): joblib stops the pool, so every
        # task without an outcome yet is reported with that error.
        error = f"the worker pool failed: {type(exc).__name__}: {exc}"
        tb = traceback.format_exc()
        for i in range(len(tasks)):
            if outcomes[i] is None:
                record((i, (), error, tb, 0.0))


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
    tasks: Sequence[Any],
    jobs: int,
    address: str | None,
    record: Callable[[_Outcome], None],
) -> None:
    ray = _import_ray()
    started = False
    if not ray.is_initialized():
        address = address or os.environ.get("RAY_ADDRESS") or None
        if address:
            ray.init(address=address)
        else:
            # Local workers get the driver's import path, as joblib's processes do, so a
            # task function importable here is importable there.
            path = os.pathsep.join(p for p in sys.path if p)
            ray.init(
                num_cpus=jobs,
                include_dashboard=False,
                runtime_env={"env_vars": {"PYTHONPATH": path}},
            )
        started = True
    try:
        remote = ray.remote(num_cpus=1)(_execute)
        index_of = {remote.remote(fn, i, task): i for i, task in enumerate(tasks)}
        pending = list(index_of)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                try:
                    record(ray.get(ref))
                except Exception as exc:  # the worker died or could not import fn
                    # Ray's message embeds the remote traceback; its last line is the cause.
                    lines = [line for line in str(exc).splitlines() if line.strip()]
                    error = f"{type(exc).__name__}: {lines[-1].strip() if lines else ''}"
                    record((index_of[ref], (), error, traceback.format_exc(), 0.0))
    finally:
        if started:
            ray.shutdown()
