"""Tasks run serially, on local processes and on a local Ray give the same results."""

from __future__ import annotations

import os
import subprocess
import sys
import threading

import pytest
from _bench_runner_tasks import Spec, Unloadable, make_rows, not_rows

from wrra.bench.runner import MissingExtraError, collect_rows, failures, run_tasks
from wrra.errors import ConfigError

# Later tasks finish first on two workers, yet results must come back in task order.
TASKS = [Spec("m", seed, delay=0.3 if seed == 0 else 0.0) for seed in range(4)]


def expected(tasks):
    """The rows computed directly, task by task."""
    return [make_rows(t) for t in tasks]


@pytest.mark.parametrize("backend", ["serial", "processes"])
def test_backends_return_every_tasks_rows_in_task_order(backend):
    results = run_tasks(make_rows, TASKS, jobs=2, backend=backend, progress=False)
    assert [r.task for r in results] == TASKS
    assert [list(r.rows) for r in results] == expected(TASKS)
    assert all(r.ok and r.error is None for r in results)


def test_processes_and_serial_give_the_same_rows():
    serial = run_tasks(make_rows, TASKS, backend="serial", progress=False)
    local = run_tasks(make_rows, TASKS, jobs=2, backend="loky", progress=False)  # the alias
    assert collect_rows(serial) == collect_rows(local)
    assert len(collect_rows(local)) == 3 * len(TASKS)


def test_a_killed_worker_costs_only_its_run_which_is_retried(tmp_path):
    marker = str(tmp_path / "died")
    tasks = [Spec("m", s, delay=0.2) for s in range(4)]
    tasks[2] = Spec("m", 2, delay=0.2, die_once=marker)
    seen = []
    results = run_tasks(
        make_rows, tasks, jobs=2, backend="processes", progress=False, on_result=seen.append
    )
    assert (tmp_path / "died").exists()  # the worker really was killed mid-run
    assert all(r.ok for r in results), [r.describe() for r in results]
    assert [list(r.rows) for r in results] == expected(tasks)
    assert [r.attempts for r in results] == [1, 1, 2, 1]
    assert sorted(r.task.seed for r in seen) == [0, 1, 2, 3]  # each reported once


def test_a_task_that_always_kills_its_worker_fails_after_the_retries():
    tasks = [Spec("m", 0), Spec("m", 1, die_always=True), Spec("m", 2)]
    results = run_tasks(make_rows, tasks, jobs=2, backend="processes", progress=False, retries=1)
    assert results[0].ok and results[2].ok
    assert results[1].error.startswith("WorkerLost: the worker running it died (exit code -9)")
    assert results[1].attempts == 2


def release_after_first(result):
    """Seed 0's run releases two runs; seed 10's a third; the others release none."""
    seed = result.task.seed
    return {0: [Spec("after", 10), Spec("after", 11)], 10: [Spec("after", 12)]}.get(seed, [])


@pytest.mark.parametrize("backend", ["serial", "processes", "ray"])
def test_released_runs_go_ahead_of_the_queue_and_their_results_follow(backend, monkeypatch):
    if backend == "ray":
        pytest.importorskip("ray")
        monkeypatch.delenv("RAY_ADDRESS", raising=False)
    tasks = [Spec("m", 0), Spec("m", 1), Spec("m", 2)]
    seen = []
    results = run_tasks(
        make_rows,
        tasks,
        jobs=1,
        backend=backend,
        progress=False,
        on_result=seen.append,
        follow_up=release_after_first,
    )
    released = [Spec("after", 10), Spec("after", 11), Spec("after", 12)]
    assert [r.task for r in results] == tasks + released
    assert [list(r.rows) for r in results] == expected(tasks + released)
    if backend != "ray":  # Ray schedules what it is given in its own order
        assert [r.task.seed for r in seen] == [0, 10, 12, 11, 1, 2]


def test_a_released_run_whose_worker_dies_is_retried(tmp_path):
    marker = str(tmp_path / "died")
    doomed = Spec("after", 10, die_once=marker)
    results = run_tasks(
        make_rows,
        [Spec("m", 0), Spec("m", 1)],
        jobs=2,
        backend="processes",
        progress=False,
        follow_up=lambda r: [doomed] if r.task.seed == 0 else [],
    )
    assert (tmp_path / "died").exists()
    assert [r.task for r in results] == [Spec("m", 0), Spec("m", 1), doomed]
    assert all(r.ok for r in results) and results[2].attempts == 2


@pytest.mark.parametrize("backend", ["processes", "ray"])
def test_a_released_run_that_cannot_be_sent_is_its_own_error(backend, monkeypatch):
    if backend == "ray":
        pytest.importorskip("ray")
        monkeypatch.delenv("RAY_ADDRESS", raising=False)
    lock = threading.Lock()
    results = run_tasks(
        make_rows,
        [Spec("m", 0)],
        jobs=1,
        backend=backend,
        progress=False,
        follow_up=lambda r: [lock] if r.task == Spec("m", 0) else [],
    )
    assert results[0].ok and results[1].task is lock
    assert "cannot be sent to a worker" in results[1].error


@pytest.mark.parametrize("backend", ["serial", "processes"])
def test_a_failing_task_is_reported_while_the_others_finish(backend):
    tasks = [Spec("m", 0), Spec("m", 1, fail=True), Spec("m", 2)]
    results = run_tasks(make_rows, tasks, jobs=2, backend=backend, progress=False)
    (failed,) = failures(results)
    assert failed is results[1]
    assert failed.error == "RuntimeError: boom on seed 1"
    assert "make_rows" in failed.traceback
    assert failed.rows == ()
    assert "seed=1" in failed.describe() and "boom on seed 1" in failed.describe()
    assert collect_rows(results) == make_rows(tasks[0]) + make_rows(tasks[2])


@pytest.mark.parametrize("backend", ["serial", "processes", "ray"])
def test_no_tasks_give_no_results_without_starting_workers(backend, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # Ray must not even be imported
    assert run_tasks(make_rows, [], jobs=2, backend=backend, progress=False) == []


def test_rows_of_the_wrong_type_are_a_task_error():
    (result,) = run_tasks(not_rows, [Spec("m", 0)], backend="serial", progress=False)
    assert result.error.startswith("TypeError: 'not_rows' returned a dict at position 0")


def test_progress_bar_counts_runs(capsys):
    run_tasks(make_rows, TASKS[1:], backend="serial", progress=True, description="bench")
    err = capsys.readouterr().err
    assert "bench" in err and "3/3" in err


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"backend": "dask"}, "backend must be one of serial, processes, loky, ray"),
        ({"retries": -1}, "retries must be an integer >= 0"),
        ({"jobs": 0}, "jobs must be a positive integer or -1"),
        ({"jobs": 2.0}, "jobs must be"),
    ],
)
def test_bad_settings_are_rejected(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        run_tasks(make_rows, TASKS, progress=False, **kwargs)


def test_unpicklable_functions_and_tasks_are_rejected_before_running():
    lock = threading.Lock()
    calls = []

    def holds_a_lock(task):
        calls.append((task, lock))
        return []

    with pytest.raises(ConfigError, match="fn cannot be sent to the workers"):
        run_tasks(holds_a_lock, TASKS, jobs=2, progress=False)
    with pytest.raises(ConfigError, match=r"task 1 \(.*\) cannot be pickled"):
        run_tasks(make_rows, [TASKS[0], lock], jobs=2, progress=False)
    assert calls == []
    # In process nothing needs pickling.
    assert len(run_tasks(holds_a_lock, TASKS, backend="serial", progress=False)) == len(TASKS)


def test_a_function_of_a_script_runs_on_the_workers(tmp_path):
    # A script's functions live in its __main__, which the workers do not import:
    # they travel by value.
    script = tmp_path / "script.py"
    script.write_text(
        "from wrra.bench.runner import run_tasks\n"
        "def double(x):\n"
        "    return []\n"
        "if __name__ == '__main__':\n"
        "    results = run_tasks(double, [1, 2, 3], jobs=2, progress=False)\n"
        "    print(all(r.ok for r in results), [r.attempts for r in results])\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env)
    assert out.stdout.strip() == "True [1, 1, 1]", out.stderr


def test_a_task_that_cannot_be_loaded_in_a_worker_is_a_task_error():
    results = run_tasks(
        make_rows, [Spec("m", 0), Unloadable()], jobs=1, backend="processes", progress=False
    )
    assert results[0].ok
    assert "cannot be loaded in a worker" in results[1].error and results[1].attempts == 1


def test_ray_backend_names_the_extra_when_ray_is_missing(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # makes `import ray` fail
    with pytest.raises(MissingExtraError, match=r"wrra\[ray\]"):
        run_tasks(make_rows, TASKS, backend="ray", progress=False)


def test_ray_backend_on_a_local_two_cpu_ray(monkeypatch):
    ray = pytest.importorskip("ray")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    assert not ray.is_initialized()
    tasks = [Spec("m", 0, delay=0.3), Spec("m", 1, fail=True), Spec("m", 2)]
    try:
        results = run_tasks(make_rows, tasks, jobs=2, backend="ray", progress=False)
        assert not ray.is_initialized()  # the local Ray it started is shut down
    finally:
        if ray.is_initialized():
            ray.shutdown()
    assert [r.task for r in results] == tasks
    assert results[1].error == "RuntimeError: boom on seed 1"
    assert list(results[0].rows) == make_rows(tasks[0])
    assert list(results[2].rows) == make_rows(tasks[2])
