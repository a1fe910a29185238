"""wrra bench perception: the noise sweep's levels, summary, knee and a tiny run."""

from __future__ import annotations

import json

import pytest

from wrra.bench.perception import (
    PerceptionEpisode,
    knee,
    noise_config,
    run_perception_benchmark,
    summarize,
    write_report,
)
from wrra.envs.config import WorldConfig
from wrra.navigation.glimpse_policy import glimpse_policy
from wrra.navigation.paper_policy import PaperPolicy
from wrra.relational.logic import Atom, Situation


def test_noise_levels_interpolate_the_presets():
    assert noise_config(0.0) == WorldConfig.preset("ideal")
    assert noise_config(1.0) == WorldConfig.preset("realistic")
    assert noise_config(2.0) == WorldConfig.preset("hard")
    half = noise_config(1.5)
    assert half.detection_probability == pytest.approx(0.8)
    assert half.odometer_noise_m == pytest.approx(0.035)
    beyond = noise_config(4.0)
    assert beyond.detection_probability == pytest.approx(0.3)
    assert beyond.range_noise_m == pytest.approx(0.24)
    with pytest.raises(ValueError, match="noise level"):
        noise_config(4.5)


def _episode(level, agent, success, wrong, in_room=4, correct=4):
    return PerceptionEpisode(
        level,
        agent,
        0,
        0,
        success,
        wrong,
        not (success or wrong),
        False,
        5,
        10.0,
        0.5 if success else 0.0,
        in_room,
        correct,
        1,
        5,
    )


def test_summary_rates_per_level_and_agent():
    rows = summarize(
        [
            _episode(0.0, "oracle", True, False),
            _episode(0.0, "oracle", False, True, correct=2),
            _episode(1.0, "oracle", True, False),
        ]
    )
    first = rows[0]
    assert (first["level"], first["agent"], first["episodes"]) == (0.0, "oracle", 2)
    assert first["success"] == 0.5 and first["wrong_belief"] == 0.5
    assert first["accuracy"] == pytest.approx(6 / 8)
    assert first["uncertain"] == pytest.approx(2 / 10)
    assert rows[1]["success"] == 1.0


def test_knee_is_where_the_curve_bends_most():
    assert knee([0, 0.5, 1, 1.5, 2], [1.0, 1.0, 0.98, 0.9, 0.5]) == 1.5
    assert knee([0, 1], [1.0, 0.5]) is None
    assert knee([0, 1, 2], [1.0, 1.0, 1.0]) is None


ROOM = "inRoom(bedroom) ∧ nonTargetRoom(bedroom) ∧ seeDoors() ∧ notAllDoorsVisited() ∧ "


def test_glimpse_policy_prefers_a_door_with_the_target_behind():
    policy = glimpse_policy()
    s = Situation.parse(
        ROOM + "seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2) ∧ targetLikelyBehind(d2)"
    )
    valid = [Atom.parse(b) for b in ("findDoor()", "goToDoor(d1)", "goToDoor(d2)")]
    assert policy.probabilities(s, valid)[Atom.parse("goToDoor(d2)")] == 1.0
    # Standing at that door, it passes it.
    at = Situation.parse(ROOM + "seeNonVisitedDoor(d2) ∧ targetLikelyBehind(d2) ∧ seeNextPlace(p3)")
    valid = [Atom.parse(b) for b in ("findDoor()", "goToDoor(d2)", "goToNextPlace(p3)")]
    assert policy.probabilities(at, valid)[Atom.parse("goToNextPlace(p3)")] == 1.0


def test_glimpse_policy_mostly_looks_past_doors_to_other_room_types():
    policy = glimpse_policy(skip=0.8)
    s = Situation.parse(ROOM + "seeNonVisitedDoor(d1) ∧ targetUnlikelyBehind(d1)")
    valid = [Atom.parse(b) for b in ("exploration()", "findDoor()", "goToDoor(d1)")]
    probs = policy.probabilities(s, valid)
    assert probs[Atom.parse("findDoor()")] == pytest.approx(0.8)
    assert probs[Atom.parse("goToDoor(d1)")] == pytest.approx(0.2)
    # Without glimpses it is the paper's policy.
    plain = Situation.parse(ROOM + "seeNonVisitedDoor(d1)")
    assert policy.probabilities(plain, valid) == PaperPolicy().probabilities(plain, valid)
    with pytest.raises(ValueError, match="skip"):
        glimpse_policy(skip=1.0)


def test_a_tiny_sweep_writes_its_table_and_plot(tmp_path):
    episodes = run_perception_benchmark(houses=1, seeds=1, levels=(0.0, 2.0), agents=("oracle",))
    assert len(episodes) == 2 and not any(e.crashed for e in episodes)
    assert episodes[0].success and episodes[0].spl == pytest.approx(1.0)
    md, js, png = write_report(episodes, tmp_path)
    assert "| 0.000 | oracle | 1 | 1.000 |" in md.read_text(encoding="utf-8")
    assert len(json.loads(js.read_text(encoding="utf-8"))) == 2
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
