"""The command-line switches of the assists (:mod:`sonobot.env.assists`), in the order they
apply: the sweep (``--sweep``), the search on the US similarity (``--us-search``), the centring
by the US image (``--us-centre``), the eased press (``--ease-press``) and the gain across the
array (``--across-gain``). Each has a switch and a JSON settings option of its config
dataclass's fields; the commands that take them (``sonobot evaluate``, ``sonobot experiment
robustness``) turn them into the list of assists that :func:`sonobot.env.assists.apply_assists`
wraps a policy's env stack in."""

from __future__ import annotations

from dataclasses import asdict, dataclass

from sonobot.env.assists import ASSISTS, assist_entry
from sonobot.utils.settings import add_switch_arguments, config_from_args


@dataclass(frozen=True)
class Finisher:
    """One assist's command-line options."""

    name: str
    """Its name in :data:`sonobot.env.assists.ASSISTS`, in results files and cache keys."""
    flag: str
    """The switch, e.g. ``--us-centre``."""
    option: str
    """The settings option (a JSON object of its config's fields)."""
    help: str
    """The switch's help."""

    @property
    def config(self) -> type:
        """Its config dataclass."""
        return ASSISTS[self.name][0]

    @property
    def settings_help(self) -> str:
        """The settings option's help."""
        return f"{self.config.__name__} fields of {self.flag} as a JSON object (default: {self.config.__name__}'s defaults)"

    def add_arguments(self, parser, help_: str | None = None) -> None:
        """The switch (with `help_` instead of its own help, if given) and the settings option."""
        add_switch_arguments(parser, self.flag, self.option, help_ or self.help, self.settings_help)

    def config_from_args(self, args):
        """The config that the parsed `args` ask for (None: switched off); ValueError as
        :func:`sonobot.utils.settings.config_from_args`."""
        return config_from_args(args, self.config, self.flag, self.option)


SEARCH_HELP = "finish the policy's command with the search on the US similarity (sonobot.env.assists.search; for still phantoms)"

FINISHERS = (
    Finisher("sweep", "--sweep", "--sweep-settings",
             "add a lateral force turning in a circle while the probe touches (sonobot.env.assists.sweep), e.g. "
             "--sweep-settings '{\"force_n\": 3, \"period_s\": 8, \"still_speed_mm_s\": 5, \"still_window_s\": 2}'"),
    Finisher("us_search", "--us-search", "--us-search-settings", SEARCH_HELP),
    Finisher("us_centre", "--us-centre", "--us-centre-settings", "centre the target along the probe's array by the US image (sonobot.env.assists.centre)"),
    Finisher("ease_press", "--ease-press", "--ease-settings",
             "ease the policy's press while it pushes sideways at the bound and the probe is stuck (sonobot.env.assists.ease)"),
    Finisher("across_gain", "--across-gain", "--across-settings",
             "multiply the policy's command across the probe's array in contact (sonobot.env.assists.across)"),
)
"""The switches, in the order their assists apply."""
BY_NAME = {f.name: f for f in FINISHERS}


def add_finisher_arguments(parser, search_help: str = SEARCH_HELP) -> None:
    """Every assist's switch and settings option (`search_help`: the search switch's help)."""
    for f in FINISHERS:
        f.add_arguments(parser, search_help if f.name == "us_search" else None)


def finisher_configs(args) -> dict:
    """{name: config} of the assists that `args` switch on, in order (ValueError for settings
    without their switch, bad JSON, unknown fields or bad values)."""
    configs = {f.name: f.config_from_args(args) for f in FINISHERS}
    return {name: c for name, c in configs.items() if c is not None}


def finisher_settings(configs: dict) -> dict:
    """{name: the config as a dict}, for results files and cache keys."""
    return {name: asdict(c) for name, c in configs.items()}


def check_fits(policy, configs: dict) -> None:
    """ValueError naming the switches and the policy unless the loaded `policy` acts by force
    (F2D) where `configs` (:func:`finisher_configs`) switch any assist on: assists set forces."""
    if configs:
        from sonobot.agents.policy import check_acts_by_force

        flags = ", ".join(BY_NAME[name].flag for name in configs)
        check_acts_by_force(policy.config.action_mode, f"{flags} set a force (policy {policy.path})")


def assist_list(configs: dict) -> list[dict]:
    """The list of assists (:func:`sonobot.env.assists.apply_assists`) of `configs`
    (:func:`finisher_configs`), in the order they apply."""
    return [assist_entry(f.name, configs[f.name]) for f in FINISHERS if f.name in configs]
