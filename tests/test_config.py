"""sonobot.config: typed dataclasses <-> TOML, --config/--set, options generated from the fields."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from typing import Literal

import pytest

from sonobot import config as cf


@dataclass(frozen=True)
class Inner:
    """A nested table."""

    n_steps: int = 2048
    """Steps per rollout."""
    rate: float = 3e-4
    """Learning rate."""


@dataclass(frozen=True)
class Demo:
    """A config with one field of each kind the layer handles."""

    runs: int = 5
    """Runs per case."""
    seconds: float = 20.0
    """Simulated seconds per run."""
    name: str = "phantom1"
    """Phantom to use."""
    mode: Literal["static", "moving"] = "static"
    """How the phantom moves."""
    offset: tuple[float, float] = (0.0, 0.0)
    """Lateral offset (mm, x and y)."""
    phantoms: tuple[str, ...] = ("phantom1", "phantom2")
    """Phantoms to run."""
    force: float | None = None
    """Optional force (N); none: the controller's own."""
    blind: bool = False
    """Whether the camera is blind."""
    extras: dict = field(default_factory=dict)
    """A free table."""
    inner: Inner = Inner()
    """Nested settings."""

    def __post_init__(self) -> None:
        if self.runs < 1:
            raise ValueError(f"runs must be >= 1, got {self.runs}")


def test_field_docs_are_the_strings_under_the_fields():
    docs = cf.field_docs(Demo)
    assert docs["runs"] == "Runs per case." and docs["offset"] == "Lateral offset (mm, x and y)."
    assert cf.field_docs(Inner)["rate"] == "Learning rate."


def test_round_trip_file_to_dataclass_to_file(tmp_path):
    text = """runs = 3
seconds = 2.5
mode = "moving"
offset = [1.0, -2.0]
phantoms = ["spine"]
force = 8.0
blind = true
extras = {us_search = {}, across_gain = {max_tilt_deg = 8.0}}

[inner]
n_steps = 64
"""
    first = tmp_path / "a.toml"
    first.write_text(text)
    cfg = cf.load(Demo, first)
    assert cfg == Demo(runs=3, seconds=2.5, mode="moving", offset=(1.0, -2.0), phantoms=("spine",), force=8.0, blind=True,
                       extras={"us_search": {}, "across_gain": {"max_tilt_deg": 8.0}}, inner=Inner(n_steps=64))
    second = cf.dump(cfg, tmp_path / "b.toml")
    assert cf.load(Demo, second) == cfg
    written = second.read_text()
    assert "# Runs per case.\nruns = 3\n" in written and "[inner]\n# Steps per rollout.\nn_steps = 64\n" in written
    assert cf.to_toml(cf.load(Demo, second)) == written  # file -> dataclass -> file is a fixed point
    assert "# force = (none)" in cf.to_toml(Demo()) and cf.from_dict(Demo, {}) == Demo()


@pytest.mark.parametrize("data, words", [
    ({"rnus": 3}, ["rnus", "runs"]),
    ({"runs": "3"}, ["runs", "integer"]),
    ({"runs": 0}, ["runs must be >= 1"]),
    ({"mode": "flying"}, ["mode", "flying", "static"]),
    ({"offset": [1.0]}, ["offset", "2 values"]),
    ({"inner": {"n_step": 1}}, ["inner.n_step", "n_steps"]),
    ({"inner": {"rate": "fast"}}, ["inner.rate", "number"]),
    ({"blind": 1}, ["blind", "true or false"]),
])
def test_bad_keys_and_values_are_refused_naming_the_key(data, words):
    with pytest.raises(ValueError) as err:
        cf.from_dict(Demo, data)
    assert all(w in str(err.value) for w in words), str(err.value)


def test_a_missing_or_broken_file_is_named(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        cf.load(Demo, tmp_path / "nope.toml")
    (tmp_path / "bad.toml").write_text("runs = = 3")
    with pytest.raises(ValueError, match="bad.toml is not TOML"):
        cf.load(Demo, tmp_path / "bad.toml")


def test_override_reads_values_as_toml_else_text():
    cfg = cf.override(Demo(), ["runs=2", "inner.rate=0.01", "name=spine", "offset=[3, 4]", "blind=true"])
    assert cfg == Demo(runs=2, inner=Inner(rate=0.01), name="spine", offset=(3.0, 4.0), blind=True)
    with pytest.raises(ValueError, match="KEY=VALUE"):
        cf.override(Demo(), ["runs"])
    with pytest.raises(ValueError, match="inner.nope"):
        cf.override(Demo(), ["inner.nope=1"])


def _parser(hand_written: bool = False) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    if hand_written:  # an option no dataclass declares (as the PPO options of agents.train)
        p.add_argument("--n-epochs", type=int, default=10)
        p.add_argument("--frame", choices=("world", "surface"), default="world")
        p.add_argument("--search", action="store_true")
    cf.add_config_arguments(p, Demo)
    return p


def test_options_are_generated_from_the_fields_with_their_docstrings_as_help():
    text = _parser().format_help()
    for words in ("--runs RUNS", "Runs per case. (default: 5)", "--inner.n-steps", "Steps per rollout.", "--blind, --no-blind",
                  "--mode {static,moving}", "--config FILE", "--set KEY=VALUE"):
        assert words in " ".join(text.split()), words
    assert "--extras" not in text  # a free table: file and --set only


def test_defaults_then_file_then_options_and_set(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('runs = 3\nseconds = 4.0\nname = "spine"\n[inner]\nn_steps = 64\n[reproduce]\nexperiment = "x"\n')
    args = _parser().parse_args(["--config", str(path), "--runs", "7", "--set", "inner.rate=0.5", "--offset", "1", "2",
                                 "--force", "none"])
    cfg = cf.config_from_args(args)
    assert cfg == Demo(runs=7, seconds=4.0, name="spine", offset=(1.0, 2.0), inner=Inner(n_steps=64, rate=0.5))
    assert args.runs == 7 and args.name == "spine"  # the values are on the namespace too
    assert cf.config_from_args(_parser().parse_args([])) == Demo()


def test_the_same_key_twice_and_unknown_keys_are_refused(tmp_path):
    with pytest.raises(ValueError, match="runs is given twice"):
        cf.config_from_args(_parser().parse_args(["--runs", "2", "--set", "runs=3"]))
    with pytest.raises(ValueError, match="rnus"):
        cf.config_from_args(_parser().parse_args(["--set", "rnus=3"]))
    path = tmp_path / "c.toml"
    path.write_text("nope = 1\n")
    with pytest.raises(ValueError, match="c.toml: unknown key nope"):
        cf.config_from_args(_parser().parse_args(["--config", str(path)]))


def test_hand_written_options_are_set_from_the_file_and_set_unless_given(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('n_epochs = 4\nfrac = 1\nsearch = true\n'.replace("frac = 1\n", ""))
    args = _parser(True).parse_args(["--config", str(path), "--set", "frame=surface"])
    cf.config_from_args(args)
    assert (args.n_epochs, args.frame, args.search) == (4, "surface", True)
    args = _parser(True).parse_args(["--config", str(path), "--n-epochs", "9"])
    cf.config_from_args(args)
    assert (args.n_epochs, args.frame, args.search) == (9, "world", True)
    args = _parser(True).parse_args([])
    cf.config_from_args(args)
    assert (args.n_epochs, args.frame, args.search) == (10, "world", False)
    with pytest.raises(ValueError, match="frame: 'sideways' is not one of"):
        cf.config_from_args(_parser(True).parse_args(["--set", "frame=sideways"]))
    with pytest.raises(ValueError, match="n_epochs is given twice"):
        cf.config_from_args(_parser(True).parse_args(["--n-epochs", "3", "--set", "n_epochs=4"]))
