"""What may finish a policy's F2D command, in the order it is applied: the search on the US
similarity (:mod:`sonobot.agents.search`, ``--us-search``), the centring by the US image
(:mod:`sonobot.agents.centre`, ``--us-centre``), the eased press (:mod:`sonobot.agents.ease`,
``--ease-press``) and the gain across the array (:mod:`sonobot.agents.across`, ``--across-gain``). Each has a switch, a JSON settings option and a config dataclass; the
commands that take them (``sonobot evaluate``, ``sonobot experiment robustness``) read them here."""

from __future__ import annotations

from dataclasses import asdict, dataclass

from sonobot.agents.across import ACROSS_HELP, ACROSS_SETTINGS_HELP, AcrossConfig, across_for
from sonobot.agents.centre import CENTRE_HELP, CENTRE_SETTINGS_HELP, CentreConfig, centrer_for
from sonobot.agents.ease import EASE_HELP, EASE_SETTINGS_HELP, EaseConfig, easer_for
from sonobot.agents.search import SEARCH_HELP, SETTINGS_HELP, SearchConfig, search_for
from sonobot.utils.settings import add_switch_arguments, config_from_args


@dataclass(frozen=True)
class Finisher:
    """One finisher's command-line options and how it is made."""

    name: str
    """Its key in results files and cache keys (the switch's argparse name)."""
    flag: str
    """The switch, e.g. ``--us-centre``."""
    option: str
    """The settings option (a JSON object of `config` fields)."""
    config: type
    """Its config dataclass."""
    help: str
    """The switch's help."""
    settings_help: str
    """The settings option's help."""
    make: object
    """``make(policy, config)``: the finisher for a loaded policy (ValueError unless it acts by force)."""

    def add_arguments(self, parser, help_: str | None = None) -> None:
        """The switch (with `help_` instead of its own help, if given) and the settings option."""
        add_switch_arguments(parser, self.flag, self.option, help_ or self.help, self.settings_help)

    def config_from_args(self, args):
        """The config that the parsed `args` ask for (None: switched off); ValueError as
        :func:`sonobot.utils.settings.config_from_args`."""
        return config_from_args(args, self.config, self.flag, self.option)


FINISHERS = (
    Finisher("us_search", "--us-search", "--us-search-settings", SearchConfig, SEARCH_HELP, SETTINGS_HELP, search_for),
    Finisher("us_centre", "--us-centre", "--us-centre-settings", CentreConfig, CENTRE_HELP, CENTRE_SETTINGS_HELP, centrer_for),
    Finisher("ease_press", "--ease-press", "--ease-settings", EaseConfig, EASE_HELP, EASE_SETTINGS_HELP, easer_for),
    Finisher("across_gain", "--across-gain", "--across-settings", AcrossConfig, ACROSS_HELP, ACROSS_SETTINGS_HELP, across_for),
)
"""The finishers, in the order they apply."""
BY_NAME = {f.name: f for f in FINISHERS}


def add_finisher_arguments(parser, search_help: str = SEARCH_HELP) -> None:
    """Every finisher's switch and settings option (`search_help`: the search switch's help)."""
    for f in FINISHERS:
        f.add_arguments(parser, search_help if f.name == "us_search" else None)


def finisher_configs(args) -> dict:
    """{name: config} of the finishers that `args` switch on, in order (ValueError for settings
    without their switch, bad JSON, unknown fields or bad values)."""
    configs = {f.name: f.config_from_args(args) for f in FINISHERS}
    return {name: c for name, c in configs.items() if c is not None}


def finisher_settings(configs: dict) -> dict:
    """{name: the config as a dict}, for results files and cache keys."""
    return {name: asdict(c) for name, c in configs.items()}


def make_finishers(policy, configs: dict) -> tuple:
    """The finishers of `configs` (:func:`finisher_configs`) for a loaded policy, in order
    (ValueError naming the policy unless it acts by force)."""
    return tuple(f.make(policy, configs[f.name]) for f in FINISHERS if f.name in configs)
