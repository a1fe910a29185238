"""Sensing and perception never read which room an object or the robot is in, and the
fast sensing path reports what casting every ray against the whole house reports."""

from __future__ import annotations

import contextlib
import math

import gymnasium
import numpy as np
import pytest

import wrra  # noqa: F401  (registers the ids)
from wrra.baselines.agents import OracleAgent
from wrra.envs.case_study import run_case_study
from wrra.envs.config import WorldConfig
from wrra.envs.generator import generate_layout
from wrra.envs.geometry import StaticGeometry
from wrra.envs.layout import HouseLayout, HouseObject
from wrra.envs.sensors import SensorSuite
from wrra.envs.world import World
from wrra.perception.situation_inference import SituationInference


class RoomRead(AssertionError):
    """Raised when sensing or perception asks which room something is in."""


def _raise(*args, **kwargs):
    raise RoomRead("sensing or perception read a room membership")


@contextlib.contextmanager
def rooms_unreadable(monkeypatch: pytest.MonkeyPatch):
    """Every room-membership accessor of the layout, geometry and world raises."""
    with monkeypatch.context() as m:
        m.setattr(HouseObject, "room", property(_raise))
        m.setattr(HouseLayout, "room", _raise)
        m.setattr(HouseLayout, "objects_in", _raise, raising=False)
        m.setattr(StaticGeometry, "room_at", _raise)
        m.setattr(World, "current_room", _raise)
        yield


def _guard(monkeypatch: pytest.MonkeyPatch, cls: type, name: str) -> None:
    """Run ``cls.name`` with the room accessors raising (the rest of the world, e.g.
    the behaviors, may still read them)."""
    original = getattr(cls, name)

    def guarded(self, *args, **kwargs):
        with rooms_unreadable(monkeypatch):
            return original(self, *args, **kwargs)

    monkeypatch.setattr(cls, name, guarded)


def test_the_guard_catches_a_room_read(monkeypatch):
    layout = generate_layout(0, family="eval")
    with rooms_unreadable(monkeypatch), pytest.raises(RoomRead):
        _ = layout.objects[0].room


def test_case_study_runs_with_sensing_and_perception_blind_to_rooms(monkeypatch):
    for cls, name in (
        (SensorSuite, "read"),
        (SensorSuite, "odometer"),
        (SituationInference, "reset"),
        (SituationInference, "update"),
    ):
        _guard(monkeypatch, cls, name)
    steps, success = run_case_study()
    assert success and len(steps) == 5


@pytest.mark.parametrize("preset", ["realistic", "hard"])
def test_noisy_episodes_run_with_sensing_and_perception_blind_to_rooms(monkeypatch, preset):
    for cls, name in (
        (SensorSuite, "read"),
        (SensorSuite, "odometer"),
        (SituationInference, "reset"),
        (SituationInference, "update"),
    ):
        _guard(monkeypatch, cls, name)
    env = gymnasium.make("wrra/HouseEval-v0", world_config=preset, houses=3).unwrapped
    agent = OracleAgent()
    situation, info = env.reset(seed=2)
    for _ in range(12):
        behavior = agent(env, situation, info["valid_behaviors"])
        situation, _, terminated, truncated, info = env.step(behavior)
        if terminated or truncated:
            break
    assert env.perception.semantic_map.places


def _frames_equal(a, b) -> None:
    assert (a.objects is None) == (b.objects is None)
    if a.objects is not None:
        assert [(d.object_id, d.camera) for d in a.objects] == [
            (d.object_id, d.camera) for d in b.objects
        ]
        for x, y in zip(a.objects, b.objects, strict=True):
            assert x.bearing == pytest.approx(y.bearing, abs=1e-5)
            assert x.range == pytest.approx(y.range, abs=1e-5)
    assert [d.door_id for d in a.doors or ()] == [d.door_id for d in b.doors or ()]
    if a.laser is not None:
        np.testing.assert_allclose(a.laser, b.laser, atol=1e-9)


@pytest.mark.parametrize("house", [0, 1, 2, 3])
def test_cheap_sensing_equals_full_sensing(house):
    layout = generate_layout(house, family="eval")
    cfg = WorldConfig()
    world = World(layout, cfg)
    geo = world.geometry
    cheap = SensorSuite(cfg, geo, ())
    full = SensorSuite(cfg, geo, (), full=True)
    rng = np.random.default_rng(house)
    poses = []
    for room in layout.rooms:
        r = room.rect
        for _ in range(6):
            x = rng.uniform(r.x0 + 0.3, r.x1 - 0.3)
            y = rng.uniform(r.y0 + 0.3, r.y1 - 0.3)
            th = rng.uniform(-math.pi, math.pi)
            poses.append((room.id, x, y, th))
            # The same pose again, and turned a little: frames reused or recomputed.
            poses.append((room.id, x, y, th))
            poses.append((room.id, x, y, th + 0.2))
    checked = 0
    for room, x, y, th in poses:
        view = geo.view(room)
        kw = dict(laser=True, objects=True, doors=True)
        a = cheap.read(view, x, y, th, rng, false_ids=[0], **kw)
        b = full.read(view, x, y, th, rng, false_ids=[0], **kw)
        _frames_equal(a, b)
        checked += len(a.objects)
    assert checked > 0


def test_full_sensing_needs_no_room_membership(monkeypatch):
    layout = generate_layout(5, family="eval")
    cfg = WorldConfig()
    world = World(layout, cfg)
    geo = world.geometry
    room = layout.rooms[0]
    x, y = room.rect.center
    view = geo.view(room.id)
    expected = [
        SensorSuite(cfg, geo, (), full=True).read(
            view,
            x,
            y,
            th,
            np.random.default_rng(0),
            laser=True,
            objects=True,
            doors=True,
            false_ids=[0],
        )
        for th in np.linspace(-math.pi, math.pi, 8)
    ]
    with rooms_unreadable(monkeypatch):
        suite = SensorSuite(cfg, geo, (), full=True)
        got = [
            suite.read(
                view,
                x,
                y,
                th,
                np.random.default_rng(0),
                laser=True,
                objects=True,
                doors=True,
                false_ids=[0],
            )
            for th in np.linspace(-math.pi, math.pi, 8)
        ]
    for a, b in zip(got, expected, strict=True):
        _frames_equal(a, b)
