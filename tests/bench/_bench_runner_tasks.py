"""Module-level task functions for the runner tests (workers import this module)."""

from __future__ import annotations

import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wrra.bench.schema import EpisodeRow


@dataclass(frozen=True)
class Spec:
    method: str
    seed: int
    episodes: int = 3
    fail: bool = False
    delay: float = 0.0
    die_once: str = ""
    """A marker file: the first attempt creates it and kills its own worker (SIGKILL)."""
    die_always: bool = False


def make_rows(spec: Spec) -> list[EpisodeRow]:
    """Seeded rows; raises for a spec marked to fail; sleeps so completion order varies."""
    if spec.fail:
        raise RuntimeError(f"boom on seed {spec.seed}")
    time.sleep(spec.delay)
    if spec.die_always or (spec.die_once and not Path(spec.die_once).exists()):
        if spec.die_once:
            Path(spec.die_once).touch()
        os.kill(os.getpid(), signal.SIGKILL)  # the worker dies mid-run
    rng = np.random.default_rng(spec.seed)
    rows, total = [], 0
    for episode in range(spec.episodes):
        behaviors = int(rng.integers(1, 6))
        total += behaviors
        success = bool(rng.random() < 0.5)
        rows.append(
            EpisodeRow(
                method=spec.method,
                seed=spec.seed,
                house="h",
                episode=episode,
                success=success,
                behaviors=behaviors,
                ticks=behaviors * 40,
                path_length=float(behaviors),
                oracle_length=2.0,
                spl=0.5 if success else 0.0,
                return_=float(rng.normal()),
                behavior_steps=total,
                phase="target",
                wall_time=0.0,
            )
        )
    return rows


def not_rows(spec: Spec) -> list[object]:
    return [{"method": spec.method}]


class Unloadable:
    """Pickles here, but unpickling it raises (as a task of a module the worker lacks)."""

    def __reduce__(self):
        return (_refuse, ())


def _refuse():
    raise ImportError("no module named 'elsewhere'")
