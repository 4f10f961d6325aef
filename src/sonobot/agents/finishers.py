"""What may finish a policy's F2D command, in the order it is applied: the search on the US
similarity (:mod:`sonobot.agents.search`, ``--us-search``), the centring by the US image
(:mod:`sonobot.agents.centre`, ``--us-centre``) and the eased press (:mod:`sonobot.agents.ease`,
``--ease-press``). Each has a switch, a JSON settings option and a config dataclass; the
commands that take them (``sonobot evaluate``, ``sonobot experiment robustness``) read them here."""

from __future__ import annotations

from dataclasses import asdict

from sonobot.agents.centre import add_centre_arguments, centre_config_from_args, centrer_for
from sonobot.agents.ease import add_ease_arguments, ease_config_from_args, easer_for
from sonobot.agents.search import SEARCH_HELP, add_search_arguments, search_config_from_args, search_for

FINISHERS = (
    ("us_search", search_config_from_args, search_for),
    ("us_centre", centre_config_from_args, centrer_for),
    ("ease_press", ease_config_from_args, easer_for),
)
"""(name, its config from the parsed args or None, a finisher for a loaded policy), in order."""


def add_finisher_arguments(parser, search_help: str = SEARCH_HELP) -> None:
    """Every finisher's switch and settings option."""
    add_search_arguments(parser, search_help)
    add_centre_arguments(parser)
    add_ease_arguments(parser)


def finisher_configs(args) -> dict:
    """{name: config} of the finishers that `args` switch on, in order (ValueError as each
    one's ``*_config_from_args``)."""
    configs = {name: read(args) for name, read, _ in FINISHERS}
    return {name: c for name, c in configs.items() if c is not None}


def finisher_settings(configs: dict) -> dict:
    """{name: the config as a dict}, for results files and cache keys."""
    return {name: asdict(c) for name, c in configs.items()}


def make_finishers(policy, configs: dict) -> tuple:
    """The finishers of `configs` (:func:`finisher_configs`) for a loaded policy, in order
    (ValueError naming the policy unless it acts by force)."""
    return tuple(make(policy, configs[name]) for name, _, make in FINISHERS if name in configs)
