"""A frozen config dataclass from the JSON object of a command-line option."""

from __future__ import annotations

import json
from dataclasses import fields


def config_from_json(cls, text: str | None, option: str):
    """``cls(**settings)`` for the JSON object `text` of the option `option` (None: ``cls()``);
    ValueError naming the option for bad JSON, something not an object or an unknown field,
    and the config's own ValueError for a bad value. JSON lists become tuples (for tuple fields)."""
    try:
        settings = json.loads(text) if text is not None else {}
    except json.JSONDecodeError as exc:
        raise ValueError(f"{option} is not JSON: {exc}") from None
    names = {f.name for f in fields(cls)}
    if not isinstance(settings, dict) or set(settings) - names:
        raise ValueError(f"{option} must be a JSON object of {cls.__name__} fields {sorted(names)}, got {text!r}")
    return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in settings.items()})


def config_from_args(args, cls, flag: str, option: str):
    """The config that the switch `flag` (e.g. ``--us-search``) and its settings `option` (e.g.
    ``--us-search-settings``, a JSON object) of the parsed `args` ask for: None without the
    switch; ValueError for settings without the switch, and as :func:`config_from_json`."""
    on = bool(getattr(args, flag.lstrip("-").replace("-", "_"), False))
    text = getattr(args, option.lstrip("-").replace("-", "_"), None)
    if text is not None and not on:
        raise ValueError(f"{option} sets up {flag}: give that too")
    return config_from_json(cls, text, option) if on else None


def add_switch_arguments(parser, flag: str, option: str, help_: str, settings_help: str) -> None:
    """The switch `flag` (e.g. ``--us-search``) and its settings `option` (``option JSON``),
    which :func:`config_from_args` reads."""
    parser.add_argument(flag, action="store_true", help=help_)
    parser.add_argument(option, default=None, metavar="JSON", help=settings_help)
