"""SarsaConfig: defaults, validation and dict round trip."""

from __future__ import annotations

import dataclasses
import math

import pytest

from wrra.errors import ConfigError
from wrra.relational import SarsaConfig


def test_defaults_are_valid_and_documented() -> None:
    config = SarsaConfig()
    assert config.policy_form == "softmax" and config.grounding == "uniform"
    source = SarsaConfig.__doc__ or ""
    assert "paper" in source


def test_transfer_defaults_are_the_chosen_ingredients() -> None:
    config = SarsaConfig()
    assert (config.abstraction, config.ground_init, config.exploration) == (
        "roles",
        "abstract",
        "abstract",
    )
    assert config.q_abstract_init < 0.0 <= config.q_init
    assert config.export_temperature < config.temperature
    names = ("abstraction", "ground_init", "exploration", "q_abstract_init", "export_temperature")
    for name in names:
        doc = _field_doc(name)
        assert "Default" in doc or "Not 0" in doc, name


def _field_doc(name: str) -> str:
    import inspect

    source = inspect.getsource(SarsaConfig)
    start = source.index(f"    {name}:")
    return source[start : source.index('"""', source.index('"""', start) + 3)]


def test_dict_round_trip_with_infinite_kappa() -> None:
    config = SarsaConfig(kappa=math.inf, seed=4, policy_form="epsilon_soft", abstraction="roles")
    data = config.to_dict()
    assert data["kappa"] == "inf"
    assert SarsaConfig.from_dict(data) == config


@pytest.mark.parametrize(
    ("field", "value", "problem"),
    [
        ("alpha", 0.0, r"in \(0.0, 1.0\]"),
        ("alpha", 1.5, r"in \(0.0, 1.0\]"),
        ("alpha", "0.5", "expected a number"),
        ("alpha_abstract", -0.1, "in"),
        ("gamma", 1.01, r"in \[0.0, 1.0\]"),
        ("epsilon", -0.1, "in"),
        ("epsilon_decay", 0.0, "in"),
        ("epsilon_min", 0.5, r"in \[0.0, 0.2\]"),
        ("policy_form", "greedy", "expected one of softmax, epsilon_soft"),
        ("temperature", 0.0, "positive"),
        ("temperature", math.inf, "positive and finite"),
        ("abstract_epsilon", 2.0, "in"),
        ("kappa", -1.0, ">= 0"),
        ("transfer_kappa", -0.5, ">= 0"),
        ("grounding", "best", "expected one of uniform, ground_values"),
        ("abstraction", "counts", "expected one of renaming, roles"),
        ("ground_init", "zero", "expected one of abstract, constant"),
        ("exploration", "softmax", "expected one of abstract, uniform"),
        ("ground_policy", "greedy", "expected one of epsilon_greedy, prior_softmax"),
        ("ground_temperature", 0.0, "positive"),
        ("q_init", math.inf, "finite"),
        ("export_average", 1.0, r"in \[0, 1\)"),
        ("export_average", -0.25, r"in \[0, 1\)"),
        ("q_abstract_init", math.nan, "NaN"),
        ("use_abstract", 1, "True or False"),
        ("stall_guard", "yes", "True or False"),
        ("seed", -1, "non-negative integer"),
        ("seed", 1.5, "non-negative integer"),
        ("gamma", True, "expected a number"),
    ],
)
def test_bad_values_name_the_field(field: str, value: object, problem: str) -> None:
    with pytest.raises(ConfigError, match=rf"SarsaConfig\.{field} = .*{problem}"):
        SarsaConfig(**{field: value})


def test_replace_validates_too() -> None:
    with pytest.raises(ConfigError, match="gamma"):
        dataclasses.replace(SarsaConfig(), gamma=2.0)


def test_unknown_field_in_a_dict() -> None:
    with pytest.raises(ConfigError, match=r"unknown field.*temprature"):
        SarsaConfig.from_dict({"temprature": 0.5})


def test_config_is_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        SarsaConfig().alpha = 0.1  # type: ignore[misc]
