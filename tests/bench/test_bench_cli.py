"""``wrra bench transfer`` and ``wrra transfer``: defaults from the protocol, own target houses."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import pytest

from wrra.bench.files import read_rows
from wrra.bench.protocol import TransferProtocol
from wrra.cli import build_parser, main
from wrra.commands import bench as bench_command
from wrra.commands import transfer as transfer_command
from wrra.envs.generator import generate_layout
from wrra.errors import CommandError


def _parse(*argv: str) -> argparse.Namespace:
    return build_parser(argv).parse_args(list(argv))


def test_every_protocol_setting_is_an_option():
    fields = {f.name for f in dataclasses.fields(TransferProtocol)}
    assert set(bench_command._PROTOCOL_OPTIONS) == fields - {"sarsa"}  # --sarsa: pairs
    assert _parse("bench", "transfer", "--out", "x").sarsa is None


def test_sarsa_overrides_reach_the_protocol_and_bad_ones_are_refused():
    import math

    for command in (("bench", "transfer"), ("transfer",)):
        args = _parse(*command, "--out", "x", "--sarsa", "temperature=0.3", "kappa=inf")
        protocol = bench_command.protocol_from_args(args, TransferProtocol())
        assert protocol.sarsa == (("temperature", 0.3), ("kappa", math.inf))
    for bad, problem in (
        ("temprature=0.3", "unknown field"),
        ("temperature=-1", "temperature"),
        ("seed=3", "seed is set per run"),
        ("temperature", "expected FIELD=VALUE"),
    ):
        args = _parse("bench", "transfer", "--out", "x", "--sarsa", bad)
        with pytest.raises(CommandError, match=problem):
            bench_command.protocol_from_args(args, TransferProtocol())


def test_command_line_defaults_are_the_protocols():
    args = _parse("bench", "transfer", "--out", "x")
    assert bench_command.protocol_from_args(args, TransferProtocol()) == TransferProtocol()
    quick = _parse("bench", "transfer", "--quick", "--out", "x")
    assert quick.quick
    assert bench_command.protocol_from_args(quick, TransferProtocol.quick()) == (
        TransferProtocol.quick()
    )
    args = _parse("transfer", "--out", "x")
    protocol = bench_command.protocol_from_args(args, transfer_command._base())
    assert protocol == TransferProtocol(methods=transfer_command.METHODS)
    assert protocol.seeds == TransferProtocol().seeds
    assert protocol.world_preset == TransferProtocol().world_preset == "realistic"
    quick = _parse("bench", "transfer", "--quick", "--world-preset", "realistic", "--out", "x")
    protocol = bench_command.protocol_from_args(quick, TransferProtocol.quick())
    assert protocol == TransferProtocol.quick(world_preset="realistic")


def test_options_reach_their_protocol_fields():
    args = _parse(
        "bench", "transfer", "--out", "x",
        "--target-family", "eval",
        "--seeds", "4",
        "--sb3-source-multiplier", "10",
        "--methods", "oracle", "dqn-transfer",
        "--target-layout", "paper", "loop",
        "--world-preset", "hard",
    )  # fmt: skip
    protocol = bench_command.protocol_from_args(args, TransferProtocol())
    assert protocol.world_preset == "hard"
    assert protocol.seeds == 4 and protocol.sb3_source_multiplier == 10.0
    assert protocol.methods == ("oracle", "dqn-transfer")
    assert protocol.target_layouts == ("paper", "loop")
    assert protocol.target_families == ("eval",)


def test_both_commands_take_the_world_preset_and_refuse_unknown_ones(capsys):
    for command in (("bench", "transfer"), ("transfer",)):
        args = _parse(*command, "--out", "x", "--world-preset", "ideal")
        assert bench_command.protocol_from_args(args, TransferProtocol()).world_preset == "ideal"
        with pytest.raises(SystemExit):
            _parse(*command, "--out", "x", "--world-preset", "noisy")
        assert "invalid choice: 'noisy'" in capsys.readouterr().err


def test_bad_settings_and_unreadable_layouts_are_command_errors(tmp_path: Path):
    with pytest.raises(CommandError, match=r"seen|source family"):
        bench_command.protocol_from_args(
            _parse("bench", "transfer", "--out", "x", "--target-family", "train"),
            TransferProtocol(),
        )
    missing = tmp_path / "nowhere.json"
    with pytest.raises(CommandError, match=r"nowhere\.json"):
        bench_command.protocol_from_args(
            _parse("bench", "transfer", "--out", "x", "--target-layout", str(missing)),
            TransferProtocol(),
        )


def test_a_users_own_house_file_is_the_target(tmp_path: Path, capsys):
    house = generate_layout(5, family="eval")
    house = dataclasses.replace(house, name="my-flat")
    path = house.save(tmp_path / "my-flat.json")
    out = tmp_path / "out"
    code = main(
        [
            "bench", "transfer",
            "--target-layout", str(path),
            "--methods", "oracle", "random",
            "--seeds", "1",
            "--target-episodes", "2",
            "--max-behaviors", "12",
            "--backend", "serial",
            "--out", str(out),
            "--no-progress",
        ]
    )  # fmt: skip
    assert code == 0
    rows = read_rows(out / "results.csv")
    assert {r.house for r in rows} == {"my-flat"}
    assert {r.method for r in rows} == {"oracle", "random"}
    assert "| oracle |" in capsys.readouterr().out


def test_an_output_path_that_is_a_file_fails_before_any_run(tmp_path: Path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("keep me")
    code = main(["bench", "transfer", "--quick", "--out", str(blocker), "--no-progress"])
    assert code == 2
    assert "--out" in capsys.readouterr().err
    assert blocker.read_text() == "keep me"


def test_the_stall_guard_flag_reaches_the_protocol():
    args = _parse("bench", "transfer", "--out", "x")
    assert bench_command.protocol_from_args(args, TransferProtocol()).stall_guard is False
    args = _parse("bench", "transfer", "--out", "x", "--stall-guard")
    assert bench_command.protocol_from_args(args, TransferProtocol()).stall_guard is True
