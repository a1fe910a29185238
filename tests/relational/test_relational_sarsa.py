"""Two-level SARSA on the fake relational env: exact updates, learning, transfer."""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

import pytest
from fake_env import FakeRelationalEnv, chain_env, house_env, stall_env

from wrra.errors import ConfigError
from wrra.navigation import NAVIGATION, PaperPolicy
from wrra.relational import (
    AbstractPolicy,
    Atom,
    SarsaConfig,
    Situation,
    TwoLevelSarsa,
    abstract,
)
from wrra.relational.abstractions import get_abstraction

P = Situation.parse
A = Atom.parse
FIND = A("findDoor()")
A_SIT = P("inRoom(r1) ∧ nonTargetRoom(r1) ∧ seeNoDoors()")
B_SIT = P("inRoom(r2) ∧ nonTargetRoom(r2) ∧ seeNoDoors()")
OPTIMAL = [A("findDoor()"), A("goToDoor(c1)"), A("goToNextPlace(p1)")]
#: The value rules before transfer-preserving initialization (these tests' numbers
#: were computed by hand for them).
OLD_VALUES = {"ground_init": "constant", "q_abstract_init": 0.0}
#: The tests keyed by renaming σ (SIGMA_DOORS) name that φ; the default is the role φ.
RENAMING_PHI = {"abstraction": "renaming"}


# --- exact values ---------------------------------------------------------------


def test_exact_q_values_after_two_episodes() -> None:
    env = chain_env()
    config = SarsaConfig(
        alpha=0.5, alpha_abstract=0.25, gamma=0.9, kappa=math.inf, seed=7, **OLD_VALUES
    )
    agent = TwoLevelSarsa(config)
    records = agent.learn(env, 2, progress=False)
    # By hand. Episode 1: Q_g(a) = 0.5·(-1) = -0.5, Q_g(b) = 0.5·10 = 5;
    # a and b share σ, so Q_ab = 0.25·(-1) = -0.25, then -0.25 + 0.25·(10 + 0.25) = 2.3125.
    # Episode 2: Q_g(a) = -0.5 + 0.5·(-1 + 0.9·5 + 0.5) = 1.5, Q_g(b) = 5 + 0.5·5 = 7.5;
    # Q_ab = 2.3125 + 0.25·(-1 + 0.9·2.3125 - 2.3125) = 2.0046875,
    # then 2.0046875 + 0.25·(10 - 2.0046875) = 4.003515625.
    assert agent.q_value(A_SIT, FIND) == 1.5
    assert agent.q_value(B_SIT, FIND) == 7.5
    assert agent.q_abstract_value(A_SIT, FIND) == 4.003515625
    assert agent.q_abstract_value(B_SIT, FIND) == 4.003515625
    assert agent.visits(A_SIT) == 2 and agent.visits(B_SIT) == 2
    assert env.reset_seeds == [7, 8]
    for i, r in enumerate(records):
        assert (r.episode, r.seed, r.episode_return, r.success) == (i, 7 + i, 9.0, True)
        assert (r.behaviors, r.ticks, r.path_length) == (2, 14, 1.0)
        assert (r.n_abstract, r.n_ground, r.levels) == (2, 0, "aa")
        assert r.actions == (FIND, FIND)
    sigma = P("inRoom(X) ∧ nonTargetRoom(X) ∧ seeNoDoors()")
    assert agent.q_abstract_table() == {sigma: {FIND: 4.003515625}}


def test_exact_values_with_ground_values_initialized_from_q_ab() -> None:
    env = chain_env()
    config = SarsaConfig(alpha=0.5, alpha_abstract=0.25, gamma=0.9, kappa=math.inf, seed=7)
    assert (config.ground_init, config.q_abstract_init) == ("abstract", -5.0)
    sigma = P("inRoom(X) ∧ nonTargetRoom(X) ∧ seeNoDoors()")
    agent = TwoLevelSarsa(config, q_abstract={sigma: {FIND: 2.0}})
    agent.learn(env, 1, progress=False)
    # By hand. a and b are met before any update, so Q_g(a) and Q_g(b) start at
    # Q_ab(σ, findDoor()) = 2. Step a: Q_g(a) = 2 + 0.5·(-1 + 0.9·2 - 2) = 1.4,
    # Q_ab = 2 + 0.25·(-1 + 0.9·2 - 2) = 1.7. Step b (terminal):
    # Q_g(b) = 2 + 0.5·(10 - 2) = 6, Q_ab = 1.7 + 0.25·(10 - 1.7) = 3.775.
    assert agent.q_value(A_SIT, FIND) == pytest.approx(1.4, abs=1e-12)
    assert agent.q_value(B_SIT, FIND) == pytest.approx(6.0, abs=1e-12)
    assert agent.q_abstract_value(A_SIT, FIND) == pytest.approx(3.775, abs=1e-12)
    # a situation not met yet would start at the current abstract value
    c_sit = P("inRoom(r3) ∧ nonTargetRoom(r3) ∧ seeNoDoors()")
    assert agent.q_value(c_sit, FIND) == pytest.approx(3.775, abs=1e-12)
    # without a value of the abstract pair, q_init
    fresh = TwoLevelSarsa(SarsaConfig(q_init=-2.0, kappa=math.inf))
    assert fresh.q_value(c_sit, FIND) == -2.0
    constant = TwoLevelSarsa(
        SarsaConfig(ground_init="constant", q_init=-2.0), q_abstract={sigma: {FIND: 2.0}}
    )
    assert constant.q_value(c_sit, FIND) == -2.0


def test_ground_values_start_from_a_transferred_q_ab() -> None:
    q = {SIGMA_DOORS: {A("goToDoor(Y)"): 3.0, FIND: 1.0}}
    config = SarsaConfig(kappa=0.0, epsilon=0.0, epsilon_min=0.0, **RENAMING_PHI)
    agent = TwoLevelSarsa(config, q_abstract=q)
    assert agent.q_value(DOORS, A("goToDoor(d2)")) == 3.0
    assert agent.q_value(DOORS, FIND) == 1.0
    # the ground level, acting greedily from the start, follows what was transferred
    assert {agent.act(DOORS, DOOR_VALID) for _ in range(20)} == {
        A("goToDoor(d1)"),
        A("goToDoor(d2)"),
    }
    blank = TwoLevelSarsa(SarsaConfig(ground_init="constant", **RENAMING_PHI), q_abstract=q)
    assert blank.q_value(DOORS, A("goToDoor(d2)")) == 0.0


def test_exploration_is_drawn_from_the_abstract_policy() -> None:
    q = {SIGMA_DOORS: {A("goToDoor(Y)"): 1.0, FIND: 0.0}}
    p_door = math.exp(2.0) / (math.exp(2.0) + 1.0)  # softmax, temperature 0.5
    guided = TwoLevelSarsa(SarsaConfig(kappa=0.0, epsilon=0.2, **RENAMING_PHI), q_abstract=q)
    # Q_g reads Q_ab: both doors are greedy; the ε-part follows π_ab grounded.
    assert guided.probabilities(DOORS, DOOR_VALID) == pytest.approx(
        {
            DOOR_VALID[0]: 0.2 * (1 - p_door),
            DOOR_VALID[1]: 0.8 / 2 + 0.2 * p_door / 2,
            DOOR_VALID[2]: 0.8 / 2 + 0.2 * p_door / 2,
        }
    )
    uniform = TwoLevelSarsa(
        SarsaConfig(kappa=0.0, epsilon=0.2, exploration="uniform", **RENAMING_PHI), q_abstract=q
    )
    assert uniform.probabilities(DOORS, DOOR_VALID) == pytest.approx(
        {DOOR_VALID[0]: 0.2 / 3, DOOR_VALID[1]: 0.4 + 0.2 / 3, DOOR_VALID[2]: 0.4 + 0.2 / 3}
    )


def test_the_prior_softmax_ground_policy_tilts_pi_ab_by_the_ground_values() -> None:
    q = {SIGMA_DOORS: {A("goToDoor(Y)"): 1.0, FIND: 0.0}}
    config = SarsaConfig(kappa=0.0, epsilon=0.2, ground_policy="prior_softmax", **RENAMING_PHI)
    agent = TwoLevelSarsa(config, q_abstract=q)
    p_door = math.exp(2.0) / (math.exp(2.0) + 1.0)  # π_ab's mass on goToDoor, τ 0.5
    pi = [1 - p_door, p_door / 2, p_door / 2]  # π_ab grounded over DOOR_VALID
    # Q_g starts at Q_ab (1, 1, 0): P ∝ π_ab · exp((Q_g − 1) / 0.5).
    tilted = [pi[0] * math.exp(-2.0), pi[1], pi[2]]
    expected = [0.8 * t / sum(tilted) + 0.2 * p for t, p in zip(tilted, pi, strict=True)]
    assert agent.probabilities(DOORS, DOOR_VALID) == pytest.approx(
        dict(zip(DOOR_VALID, expected, strict=True))
    )
    # A ground value learned apart moves the choice as far as the values differ.
    agent.q_ground[(DOORS, DOOR_VALID[2])] = 3.0
    tilted = [pi[0] * math.exp(-6.0), pi[1] * math.exp(-4.0), pi[2]]
    expected = [0.8 * t / sum(tilted) + 0.2 * p for t, p in zip(tilted, pi, strict=True)]
    assert agent.probabilities(DOORS, DOOR_VALID) == pytest.approx(
        dict(zip(DOOR_VALID, expected, strict=True))
    )
    # Greedy: all on the most likely ground behavior.
    greedy = agent.probabilities(DOORS, DOOR_VALID, greedy=True)
    assert greedy == {DOOR_VALID[0]: 0.0, DOOR_VALID[1]: 0.0, DOOR_VALID[2]: 1.0}
    # Ground SARSA alone has no π_ab to tilt: ε-greedy as before.
    config = SarsaConfig(use_abstract=False, epsilon=0.3, ground_policy="prior_softmax")
    alone = TwoLevelSarsa(config)
    alone.q_ground[(DOORS, DOOR_VALID[1])] = 1.0
    assert alone.probabilities(DOORS, DOOR_VALID) == pytest.approx(
        {DOOR_VALID[0]: 0.1, DOOR_VALID[1]: 0.8, DOOR_VALID[2]: 0.1}
    )


def test_ground_sarsa_alone_has_no_abstract_table() -> None:
    agent = TwoLevelSarsa(SarsaConfig(alpha=0.5, gamma=0.9, use_abstract=False))
    records = agent.learn(chain_env(), 2, progress=False)
    assert agent.q_value(A_SIT, FIND) == 1.5
    assert agent.q_value(B_SIT, FIND) == 7.5
    assert agent.q_abstract_table() == {}
    assert [r.levels for r in records] == ["gg", "gg"]
    with pytest.raises(ConfigError, match="use_abstract"):
        agent.abstract_policy()


def test_truncation_bootstraps_and_is_not_a_success() -> None:
    env = chain_env()
    env.max_steps = 1
    config = SarsaConfig(alpha=0.5, alpha_abstract=0.25, gamma=0.9, kappa=math.inf, **OLD_VALUES)
    agent = TwoLevelSarsa(config)
    records = agent.learn(env, 2, progress=False)
    # Q_g(b) stays 0: Q_g(a) = -0.5, then -0.5 + 0.5·(-1 + 0 + 0.5) = -0.75.
    # Q_ab bootstraps from its own σ: -0.25, then -0.25 + 0.25·(-1 + 0.9·(-0.25) + 0.25).
    assert agent.q_value(A_SIT, FIND) == -0.75
    assert agent.q_value(B_SIT, FIND) == 0.0
    assert agent.q_abstract_value(A_SIT, FIND) == pytest.approx(-0.49375, abs=1e-15)
    assert [(r.truncated, r.success, r.behaviors, r.levels) for r in records] == [
        (True, False, 1, "a")
    ] * 2
    assert agent.visits(B_SIT) == 0  # the bootstrap action was never executed


# --- policies of the learner ------------------------------------------------------

DOORS = P("inRoom(hall) ∧ seeNonVisitedDoor(d1) ∧ seeNonVisitedDoor(d2)")
DOOR_VALID = [A("findDoor()"), A("goToDoor(d1)"), A("goToDoor(d2)")]
#: φ(DOORS): the renaming φ (the default) gives the two unvisited doors a variable each ...
SIGMA_DOORS = P("inRoom(X) ∧ seeNonVisitedDoor(Y) ∧ seeNonVisitedDoor(Z)")
#: ... the role φ one for both.
SIGMA_DOORS_ROLES = P("inRoom(X) ∧ seeNonVisitedDoor(Y)")


@pytest.mark.parametrize(
    ("abstraction", "sigma"), [("roles", SIGMA_DOORS_ROLES), ("renaming", SIGMA_DOORS)]
)
def test_softmax_and_epsilon_soft_abstract_policies(abstraction: str, sigma: Situation) -> None:
    q = {sigma: {A("goToDoor(Y)"): 1.0, FIND: 0.0}}
    config = SarsaConfig(kappa=math.inf, temperature=0.5, abstraction=abstraction)
    soft = TwoLevelSarsa(config, q_abstract=q)
    p_door = math.exp(2.0) / (math.exp(2.0) + 1.0)
    probs = soft.probabilities(DOORS, DOOR_VALID)
    assert probs == pytest.approx(
        {DOOR_VALID[0]: 1 - p_door, DOOR_VALID[1]: p_door / 2, DOOR_VALID[2]: p_door / 2}
    )
    config = SarsaConfig(
        kappa=math.inf, policy_form="epsilon_soft", abstract_epsilon=0.2, abstraction=abstraction
    )
    eps = TwoLevelSarsa(config, q_abstract=q)
    assert eps.probabilities(DOORS, DOOR_VALID) == pytest.approx(
        {DOOR_VALID[0]: 0.1, DOOR_VALID[1]: 0.45, DOOR_VALID[2]: 0.45}
    )


def test_a_starting_policy_is_blended_with_the_learned_one() -> None:
    start = AbstractPolicy({SIGMA_DOORS: {FIND: 1.0}})
    q = {SIGMA_DOORS: {A("goToDoor(Y)"): 1.0, FIND: 0.0}}
    config = SarsaConfig(kappa=math.inf, **RENAMING_PHI)
    kept = TwoLevelSarsa(config, abstract_policy=start, q_abstract=q)
    assert kept.probabilities(DOORS, DOOR_VALID)[FIND] == pytest.approx(1.0)
    ignored = TwoLevelSarsa(
        replace(config, transfer_kappa=0.0), abstract_policy=start, q_abstract=q
    )
    p_door = math.exp(2.0) / (math.exp(2.0) + 1.0)
    assert ignored.probabilities(DOORS, DOOR_VALID)[FIND] == pytest.approx(1 - p_door)


def test_mixing_schedule_moves_from_abstract_to_ground() -> None:
    agent = TwoLevelSarsa(SarsaConfig(kappa=1.0, seed=2))
    records = agent.learn(chain_env(), 200, progress=False)
    assert records[0].levels == "aa"  # n(s) = 0: π_ab acts with probability 1
    late = "".join(r.levels for r in records[100:])
    # P(abstract) = 1 / (1 + n) with n >= 100 here
    assert late.count("a") / len(late) < 0.05
    never = TwoLevelSarsa(SarsaConfig(kappa=0.0)).learn(chain_env(), 3, progress=False)
    assert {r.levels for r in never} == {"gg"}


def doors_env() -> FakeRelationalEnv:
    """Two interchangeable doors: d1 leads to the goal, d2 to a trap."""
    return FakeRelationalEnv(
        {"s": DOORS, "goal": P("inTargetRoom()"), "trap": P("inRoom(bathroom)")},
        {"s": {A("goToDoor(d1)"): ("goal", 10.0), A("goToDoor(d2)"): ("trap", -5.0)}},
        start="s",
        outcomes={"goal": True, "trap": False},
    )


def test_grounding_rules() -> None:
    by_values = TwoLevelSarsa(SarsaConfig(kappa=math.inf, grounding="ground_values", seed=1))
    records = by_values.learn(doors_env(), 60, progress=False)
    assert all(r.success for r in records[-20:])
    uniform = TwoLevelSarsa(SarsaConfig(kappa=math.inf, grounding="uniform", seed=1))
    rate = sum(r.success for r in uniform.learn(doors_env(), 400, progress=False)) / 400
    assert 0.4 < rate < 0.6  # one abstract behavior, two groundings picked uniformly


# --- learning and transfer --------------------------------------------------------


@pytest.mark.parametrize("use_abstract", [True, False])
def test_learns_the_optimal_policy_of_a_tiny_mdp(use_abstract: bool) -> None:
    env = house_env("c1", "c2", "p1")
    agent = TwoLevelSarsa(SarsaConfig(seed=0, use_abstract=use_abstract))
    agent.learn(env, 300, progress=False)
    (record,) = agent.evaluate(env, 1)
    assert list(record.actions) == OPTIMAL
    assert record.episode_return == 8.0 and record.success
    s1 = env.situations["s1"]
    valid = sorted(env.transitions["s1"], key=str)
    assert agent.act(s1, valid, greedy=True) == A("goToDoor(c1)")


def test_transfer_to_a_renamed_house(tmp_path: Path) -> None:
    source = TwoLevelSarsa(SarsaConfig(seed=0))
    source.learn(house_env("c1", "c2", "p1"), 300, progress=False)
    policy_path, q_path = tmp_path / "policy.json", tmp_path / "q.json"
    source.save(policy_path, q_path)
    policy = AbstractPolicy.load(policy_path)
    sigma1 = P(
        "inRoom(X) ∧ nonTargetRoom(X) ∧ seeDoors() ∧ notAllDoorsVisited() ∧ "
        "seeNonVisitedDoor(Y) ∧ seeVisitedDoor(Z)"
    )
    row = policy.row(sigma1)
    assert row is not None and max(row, key=row.__getitem__) == A("goToDoor(Y)")

    # the unseen house: other constants, and the good door now sorts last
    target = house_env("k9", "k7", "q5")
    transferred, scratch = 0, 0
    for seed in range(20):
        agent = TwoLevelSarsa.from_transfer(SarsaConfig(seed=seed), policy_path, q_path)
        assert agent.sizes["q_ground"] == 0
        transferred += agent.learn(target, 1, progress=False)[0].success
        fresh = TwoLevelSarsa(SarsaConfig(seed=seed))
        scratch += fresh.learn(target, 1, progress=False)[0].success
    assert transferred >= 18
    assert scratch < transferred


def test_the_paper_policy_as_a_starting_policy() -> None:
    env = house_env("k9", "k7", "q5")
    wins = 0
    for seed in range(10):
        agent = TwoLevelSarsa(SarsaConfig(seed=seed), abstract_policy=PaperPolicy())
        (record,) = agent.learn(env, 1, progress=False)
        wins += record.success and list(record.actions) == [
            A("findDoor()"),
            A("goToDoor(k9)"),
            A("goToNextPlace(q5)"),
        ]
    assert wins == 10


def test_exported_policy_covers_what_was_met() -> None:
    agent = TwoLevelSarsa(SarsaConfig(seed=0))
    agent.learn(house_env("c1", "c2", "p1"), 30, progress=False)
    policy = agent.abstract_policy()
    assert len(policy) == 3  # s0, s1, s2 have three different abstractions
    assert policy.metadata["episodes"] == 30
    for row in policy.table.values():
        assert sum(row.values()) == pytest.approx(1.0)


def test_the_exported_policy_is_greedier_than_the_acting_one() -> None:
    q = {SIGMA_DOORS: {A("goToDoor(Y)"): 1.0, FIND: 0.0}}
    config = SarsaConfig(kappa=math.inf, export_temperature=0.25, **RENAMING_PHI)
    agent = TwoLevelSarsa(config, q_abstract=q)
    acting = agent.probabilities(DOORS, DOOR_VALID)  # at temperature 0.5
    assert acting[FIND] == pytest.approx(1.0 / (1.0 + math.exp(2.0)))
    row = agent.abstract_policy().row(DOORS)
    assert row is not None
    assert row[FIND] == pytest.approx(1.0 / (1.0 + math.exp(4.0)))  # a step worse: e^-4
    assert row[A("goToDoor(Y)")] == pytest.approx(1.0 / (1.0 + math.exp(-4.0)))


# --- running episodes -------------------------------------------------------------


def test_same_seed_same_run_and_learning_continues_across_calls() -> None:
    def run(split: bool) -> list:
        agent = TwoLevelSarsa(SarsaConfig(seed=11))
        env = house_env("c1", "c2", "p1")
        if split:
            return agent.learn(env, 20, progress=False) + agent.learn(env, 20, progress=False)
        return agent.learn(env, 40, progress=False)

    assert run(True) == run(False)
    assert [r.episode for r in run(True)] == list(range(40))
    assert [r.seed for r in run(True)][-1] == 11 + 39


def test_callback_stops_and_reset_seeds_are_used() -> None:
    env = chain_env()
    agent = TwoLevelSarsa()
    seen = []
    records = agent.learn(
        env,
        5,
        callback=lambda r: seen.append(r.seed) or len(seen) < 2,
        progress=False,
        reset_seeds=[40, 41, 42, 43, 44],
    )
    assert len(records) == 2 and seen == [40, 41] and env.reset_seeds == [40, 41]
    with pytest.raises(ValueError, match="reset_seeds has 1 seeds for 2 episodes"):
        agent.learn(env, 2, reset_seeds=[1], progress=False)


def test_evaluate_does_not_learn() -> None:
    env = house_env("c1", "c2", "p1")
    agent = TwoLevelSarsa(SarsaConfig(seed=0))
    agent.learn(env, 10, progress=False)
    before = (agent.q_abstract_table(), agent.sizes["q_ground"], agent.episodes_done)
    q_before = agent.q_value(env.situations["s1"], A("goToDoor(c1)"))
    records = agent.evaluate(env, 3, greedy=False)
    assert [r.episode for r in records] == [0, 1, 2]
    assert (agent.q_abstract_table(), agent.sizes["q_ground"], agent.episodes_done) == before
    assert agent.q_value(env.situations["s1"], A("goToDoor(c1)")) == q_before


def test_progress_bar_with_and_without_tqdm(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    records = TwoLevelSarsa().learn(chain_env(), 3, progress=True)
    assert len(records) == 3
    assert "learn" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)  # import now fails
    records = TwoLevelSarsa().learn(chain_env(), 3, progress=True)
    assert len(records) == 3
    assert capsys.readouterr().err == ""


def test_act_records_the_level() -> None:
    agent = TwoLevelSarsa(SarsaConfig(kappa=0.0))
    assert agent.act(DOORS, DOOR_VALID) in DOOR_VALID
    assert agent.last_level == "ground"
    agent = TwoLevelSarsa(SarsaConfig(kappa=math.inf))
    agent.act(DOORS, DOOR_VALID, greedy=True)
    assert agent.last_level == "abstract"


class _BadEnv(FakeRelationalEnv):
    def __init__(self, mode: str) -> None:
        env = chain_env()
        super().__init__(env.situations, env.transitions, "a", env.outcomes)
        self.mode = mode

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed)
        if self.mode == "observation":
            return str(obs), info
        if self.mode == "no valid":
            del info["valid_behaviors"]
        if self.mode == "empty":
            info["valid_behaviors"] = []
        return obs, info


@pytest.mark.parametrize(
    ("mode", "error", "problem"),
    [
        ("observation", TypeError, "observations must be Situations"),
        ("no valid", ValueError, "valid_behaviors"),
        ("empty", ValueError, "no valid behavior in"),
    ],
)
def test_env_errors(mode: str, error: type[Exception], problem: str) -> None:
    with pytest.raises(error, match=problem):
        TwoLevelSarsa().learn(_BadEnv(mode), 1, progress=False)


def test_construction_errors() -> None:
    with pytest.raises(ConfigError, match="use_abstract"):
        TwoLevelSarsa(SarsaConfig(use_abstract=False), abstract_policy=PaperPolicy())
    with pytest.raises(TypeError, match="abstract_probabilities"):
        TwoLevelSarsa(abstract_policy=object())  # type: ignore[arg-type]
    with pytest.raises(RuntimeError, match="begin"):
        TwoLevelSarsa().observe(0.0, A_SIT, [FIND], False)


# --- one acting rule --------------------------------------------------------------


@pytest.mark.parametrize(
    "config",
    [
        SarsaConfig(kappa=1.0, epsilon=0.3, seed=3, **RENAMING_PHI),
        SarsaConfig(kappa=1.0, epsilon=0.3, seed=3, abstraction="roles"),
        SarsaConfig(kappa=2.0, epsilon=0.5, exploration="uniform", grounding="ground_values"),
        SarsaConfig(kappa=1.0, policy_form="epsilon_soft", abstract_epsilon=0.3, seed=5),
        SarsaConfig(kappa=1.0, epsilon=0.3, ground_policy="prior_softmax", seed=6, **RENAMING_PHI),
    ],
)
def test_probabilities_are_the_frequencies_of_act(config: SarsaConfig) -> None:
    s = P(f"{DOORS} ∧ seeVisitedDoor(d3) ∧ seeNextPlace(p4)")
    valid = [*DOOR_VALID, A("goToDoor(d3)"), A("goToNextPlace(p4)")]
    sigma = get_abstraction(config.abstraction).abstract(s)
    door, place = (
        sorted({a.args[0] for a in sigma.atoms if a.predicate == p})[0]
        for p in ("seeNonVisitedDoor", "seeNextPlace")
    )
    start = AbstractPolicy({sigma: {Atom("goToNextPlace", (place,)): 0.6, FIND: 0.4}})
    q = {sigma: {Atom("goToDoor", (door,)): 1.0, FIND: 0.2}}
    agent = TwoLevelSarsa(config, abstract_policy=start, q_abstract=q)
    agent.n_ground[s] = 1  # both levels act with visible weight
    agent.q_ground[(s, A("goToDoor(d2)"))] = 4.0  # a ground value apart from Q_ab
    expected = agent.probabilities(s, valid)
    assert sum(expected.values()) == pytest.approx(1.0)
    n = 8_000
    counts = dict.fromkeys(valid, 0)
    for _ in range(n):
        counts[agent.act(s, valid)] += 1
    for behavior in valid:
        p = expected[behavior]
        assert counts[behavior] / n == pytest.approx(p, abs=4 * math.sqrt(p * (1 - p) / n) + 1e-9)


def test_greedy_probabilities_put_all_mass_on_the_greedy_choice() -> None:
    q = {SIGMA_DOORS: {A("goToDoor(Y)"): 1.0, FIND: 0.0}}
    agent = TwoLevelSarsa(SarsaConfig(kappa=math.inf, **RENAMING_PHI), q_abstract=q)
    greedy = agent.probabilities(DOORS, DOOR_VALID, greedy=True)
    assert greedy == {DOOR_VALID[0]: 0.0, DOOR_VALID[1]: 0.5, DOOR_VALID[2]: 0.5}
    assert {agent.act(DOORS, DOOR_VALID, greedy=True) for _ in range(30)} == set(DOOR_VALID[1:])


# --- generalization over the number of doors ---------------------------------------


def many_doors_house(n: int) -> FakeRelationalEnv:
    """house_env with ``n`` unvisited doors in view, all leading on."""
    env = house_env("c1", "c2", "p1")
    s1 = env.situations["s1"].union(Atom("seeNonVisitedDoor", (f"c{i}",)) for i in range(3, n + 2))
    env.situations["s1"] = s1
    for i in range(3, n + 2):
        env.transitions["s1"][Atom("goToDoor", (f"c{i}",))] = ("s2", -1.0)
    env.situations["s2"] = s1.union([Atom("seeNextPlace", ("p1",))])
    return env


@pytest.mark.parametrize(("abstraction", "covered"), [("roles", True), ("renaming", False)])
def test_a_policy_learned_with_one_door_applies_with_many(
    tmp_path: Path, abstraction: str, covered: bool
) -> None:
    source = TwoLevelSarsa(SarsaConfig(seed=0, abstraction=abstraction))
    source.learn(house_env("c1", "c2", "p1"), 300, progress=False)
    source.save(tmp_path / "policy.json", tmp_path / "q.json")
    alone = SarsaConfig(kappa=math.inf, transfer_kappa=math.inf, abstraction=abstraction)
    agent = TwoLevelSarsa.from_transfer(alone, tmp_path / "policy.json", tmp_path / "q.json")
    target = many_doors_house(4)
    s1 = target.situations["s1"]
    valid = sorted(target.transitions["s1"], key=str)
    probs = agent.probabilities(s1, valid)
    to_unvisited = sum(
        p for b, p in probs.items() if b.predicate == "goToDoor" and b.args != ("c2",)
    )
    assert (to_unvisited > 0.9) is covered


def test_a_q_table_of_another_phi_is_refused(tmp_path: Path) -> None:
    source = TwoLevelSarsa(SarsaConfig(abstraction="roles"))
    source.learn(chain_env(), 2, progress=False)
    source.save(tmp_path / "policy.json", tmp_path / "q.json")
    with pytest.raises(ConfigError, match="Q_ab over the 'roles' abstraction"):
        TwoLevelSarsa.from_transfer(
            SarsaConfig(**RENAMING_PHI), tmp_path / "policy.json", tmp_path / "q.json"
        )


@pytest.mark.parametrize("grounding", ["uniform", "ground_values"])
def test_acting_samples_the_distribution_that_probabilities_reports(grounding: str) -> None:
    agent = TwoLevelSarsa(SarsaConfig(kappa=2.0, epsilon=0.3, grounding=grounding, seed=5))
    agent.learn(house_env("c1", "c2", "p1"), 5, progress=False)
    s1 = house_env("c1", "c2", "p1").situations["s1"]
    valid = sorted(house_env("c1", "c2", "p1").transitions["s1"], key=str)
    expected = agent.probabilities(s1, valid)
    assert sum(expected.values()) == pytest.approx(1.0)
    assert len({round(p, 6) for p in expected.values()}) > 1  # not uniform
    n = 20_000
    counts = {b: 0 for b in valid}
    for _ in range(n):
        counts[agent.act(s1, valid)] += 1
    for b in valid:
        p = expected[b]
        assert abs(counts[b] / n - p) < 4 * math.sqrt(p * (1 - p) / n) + 1e-9


def test_exported_policy_counts_the_visits_of_each_abstract_situation() -> None:
    agent = TwoLevelSarsa(SarsaConfig(seed=0))
    env = house_env("c1", "c2", "p1")
    agent.learn(env, 10, progress=False)
    visits = agent.abstract_policy().metadata["visits"]
    by_sigma: dict[str, int] = {}
    for name, s in env.situations.items():
        if name in ("s0", "s1", "s2"):
            key = str(abstract(s))
            by_sigma[key] = by_sigma.get(key, 0) + agent.visits(s)
    assert visits == by_sigma and sum(visits.values()) > 10


# --- export of Q_ab averaged over the last episodes ------------------------------


def _snapshots(config: SarsaConfig, episodes: int) -> tuple[TwoLevelSarsa, list[dict]]:
    agent = TwoLevelSarsa(config)
    snaps: list[dict] = []
    agent.learn(
        house_env("c1", "c2", "p1"),
        episodes,
        callback=lambda r: snaps.append(dict(agent.q_abstract)) or None,
        progress=False,
    )
    return agent, snaps


def test_the_export_averages_q_ab_over_the_last_episodes_of_learning(tmp_path: Path) -> None:
    agent, snaps = _snapshots(SarsaConfig(seed=3, export_average=0.25), 12)
    last = snaps[-3:]  # ⌈0.25 · 12⌉ = 3 episodes
    exported = agent.exported_q_abstract()
    assert exported.keys() == agent.q_abstract.keys()
    for key, value in exported.items():
        present = [s[key] for s in last if key in s]
        assert value == pytest.approx(sum(present) / len(present))
    assert any(exported[k] != agent.q_abstract[k] for k in exported)  # not the final values
    # Acting keeps the current values; the saved Q_ab and π_ab are the averaged ones.
    sigma, alpha = next(iter(exported))
    assert agent.q_abstract_table()[sigma][alpha] == agent.q_abstract[(sigma, alpha)]
    agent.save(tmp_path / "policy.json", tmp_path / "q.json")
    loaded = TwoLevelSarsa.from_transfer(
        SarsaConfig(), tmp_path / "policy.json", tmp_path / "q.json", vocabulary=NAVIGATION
    )
    assert loaded.q_abstract == pytest.approx(exported)
    # π_ab is the softmax of the averaged values at the export temperature.
    tau = agent.config.export_temperature
    for sigma, row in agent.abstract_policy().table.items():
        init = agent.config.q_abstract_init
        values = {alpha: exported.get((sigma, alpha), init) for alpha in row}
        top = max(values.values())
        weights = {alpha: math.exp((v - top) / tau) for alpha, v in values.items()}
        total = sum(weights.values())
        assert row == pytest.approx({alpha: w / total for alpha, w in weights.items()})


def test_no_averaging_exports_the_final_values_and_learning_is_unchanged() -> None:
    averaged, snaps_avg = _snapshots(SarsaConfig(seed=4, export_average=0.5), 10)
    final, snaps = _snapshots(SarsaConfig(seed=4), 10)
    assert snaps_avg == snaps  # averaging only reads the table
    assert final.exported_q_abstract() == final.q_abstract
    assert final.abstract_policy().table != averaged.abstract_policy().table


def test_each_learn_call_averages_its_own_last_episodes() -> None:
    agent, _ = _snapshots(SarsaConfig(seed=5, export_average=0.5), 8)
    snaps: list[dict] = []
    agent.learn(
        house_env("c1", "c2", "p1"),
        2,
        callback=lambda r: snaps.append(dict(agent.q_abstract)) or None,
        progress=False,
    )
    (only,) = snaps[-1:]  # ⌈0.5 · 2⌉ = 1: the last episode of the second call
    assert agent.exported_q_abstract() == only


# --- the stall guard --------------------------------------------------------------


@pytest.mark.parametrize("guard", [False, True])
def test_the_stall_guard_does_not_repeat_a_behavior_that_changed_nothing(guard: bool) -> None:
    env = stall_env()
    config = SarsaConfig(seed=0, kappa=math.inf, stall_guard=guard)
    agent = TwoLevelSarsa(config)
    a = env.situations["a"]
    sigma = agent.phi.abstract(a)
    agent.q_abstract[(sigma, Atom("exploration"))] = 5.0  # π_ab: exploration() ≈ 1
    agent.q_abstract[(sigma, Atom("findDoor"))] = -5.0
    (record,) = agent.evaluate(env, 1, greedy=False)
    if guard:  # one stall, then the only other behavior
        assert record.actions == (Atom("exploration"), Atom("findDoor")) and record.success
    else:
        assert set(record.actions) == {Atom("exploration")} and record.truncated
    # Learning never uses it: the same learner learns as without the guard.
    learned = [
        TwoLevelSarsa(replace(config, stall_guard=g)).learn(stall_env(), 5, progress=False)
        for g in (False, True)
    ]
    assert learned[0] == learned[1]
