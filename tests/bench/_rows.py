"""Hand-made result rows for the bench tests."""

from __future__ import annotations

from wrra.bench.schema import EpisodeRow


def row(method="m", seed=0, house="h", episode=0, success=True, behaviors=1, **kw) -> EpisodeRow:
    values = dict(
        method=method,
        seed=seed,
        house=house,
        episode=episode,
        success=success,
        behaviors=behaviors,
        ticks=10 * behaviors,
        path_length=2.0,
        oracle_length=1.5,
        spl=0.75 if success else 0.0,
        return_=1.0 if success else -1.0,
        behavior_steps=behaviors,
        phase="target",
        wall_time=0.01,
    )
    values.update(kw)
    return EpisodeRow(**values)


def run(method, seed, successes, behaviors, house="h", phase="target", ticks=None):
    """Rows of one run with cumulative behavior steps."""
    rows, total = [], 0
    for i, (s, b) in enumerate(zip(successes, behaviors, strict=True)):
        total += b
        rows.append(
            row(
                method,
                seed,
                house,
                i,
                bool(s),
                b,
                behavior_steps=total,
                phase=phase,
                ticks=ticks[i] if ticks else 10 * b,
            )
        )
    return rows
