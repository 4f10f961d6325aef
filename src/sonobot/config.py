"""Typed config dataclasses <-> TOML files and command-line options.

A config is a (frozen) dataclass whose fields carry a type and, in the string literal under
each field, its documentation. This module

- reads a TOML file into such a dataclass (:func:`load`, :func:`from_dict`) and writes one
  back (:func:`dump`, :func:`to_toml`, with each field's docstring as a comment), nested
  dataclasses as TOML tables;
- applies ``key.sub=value`` overrides (:func:`override`), the value read as a TOML value
  (``3``, ``0.5``, ``true``, ``"text"``, ``[1, 2]``) or else as a bare string;
- generates argparse options from the fields (:func:`add_config_arguments`): ``--field-name``
  (``--table.field-name`` for a nested table), the field's docstring as its help, plus
  ``--config FILE`` and ``--set KEY=VALUE``; :func:`config_from_args` returns the config of
  defaults <- file <- options and ``--set`` (an option and a ``--set`` of the same key are refused).

Every bad key or value is a ``ValueError`` that names the key (dotted) and what is wrong.

Options that a parser holds but no dataclass declares yet (e.g. the PPO options of
:mod:`sonobot.agents.train` that the learning experiments add by hand) can be set by their
argparse name from the same file and ``--set``: :func:`add_config_arguments` takes them over
when it is called after them, typed by their own ``type`` and ``choices``.

Why a small generator of our own rather than tyro, jsonargparse or simple-parsing: the
command line is argparse with lazily imported subcommands (``sonobot --help`` imports no
experiment), several options are still added by hand in modules shared with ``sonobot
train``/``evaluate``, and files are TOML read by the standard library's ``tomllib``.
tyro and simple-parsing want to own the parser (their own ``ArgumentParser`` or entry
point); jsonargparse reads attribute docstrings only through extra packages and speaks
YAML first. Composing with the existing parsers in one module of plain argparse reads
better than adapting them, and adds no dependency.

>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class Demo:
...     runs: int = 5
...     '''Runs per case.'''
>>> override(Demo(), ["runs=2"])
Demo(runs=2)
>>> print(to_toml(Demo(runs=3)), end="")  # a class defined here has no source: no comment
runs = 3
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import json
import math
import textwrap
import tomllib
import types
import typing
from pathlib import Path

RESERVED_TABLE = "reproduce"
"""A table of a config file that the experiment's settings leave out: what ``sonobot reproduce`` reads."""
_UNSET = object()
"""Default of an option taken over by :func:`add_config_arguments`: not given on the command line."""


# ---------------------------------------------------------------------------- field docs and types


def field_docs(cls) -> dict[str, str]:
    """{field name: the string literal under the field} of dataclass `cls` and its bases
    (empty where the source cannot be read, e.g. a class defined in a REPL)."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if not dataclasses.is_dataclass(klass):
            continue
        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(klass)))
        except (OSError, TypeError, SyntaxError):
            continue
        body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
        for node, nxt in zip(body, body[1:]):
            if (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and isinstance(nxt, ast.Expr)
                    and isinstance(nxt.value, ast.Constant) and isinstance(nxt.value.value, str)):
                docs[node.target.id] = inspect.cleandoc(nxt.value.value)
    return docs


def _hints(cls) -> dict[str, object]:
    return typing.get_type_hints(cls)


def _optional(tp) -> tuple[object, bool]:
    """(the type without None, whether None is allowed)."""
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0], len(args) < len(typing.get_args(tp))
    return tp, False


def _convert(tp, value, key: str):
    """`value` (as read from TOML, or parsed from the command line) as type `tp`; ValueError naming `key`."""
    inner, nullable = _optional(tp)
    if value is None:
        if nullable or tp is typing.Any:
            return None
        raise ValueError(f"{key}: None is not a {_type_name(tp)}")
    origin = typing.get_origin(inner)
    if inner is typing.Any or inner is object:
        return value
    if dataclasses.is_dataclass(inner):
        if dataclasses.is_dataclass(value) and isinstance(value, inner):
            return value
        if not isinstance(value, dict):
            raise ValueError(f"{key}: expected a table of {inner.__name__} fields, got {value!r}")
        return from_dict(inner, value, prefix=f"{key}.")
    if origin is typing.Literal:
        choices = typing.get_args(inner)
        if value not in choices:
            raise ValueError(f"{key}: {value!r} is not one of {list(choices)}")
        return value
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            raise ValueError(f"{key}: expected a list, got {value!r}")
        args = typing.get_args(inner)
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise ValueError(f"{key}: expected {len(args)} values, got {len(value)} ({value!r})")
            items = [_convert(a, v, f"{key}[{i}]") for i, (a, v) in enumerate(zip(args, value))]
        else:
            item = args[0] if args else typing.Any
            items = [_convert(item, v, f"{key}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict or inner is dict:
        inner = dict
    if inner in _SCALARS:
        accepted, what = _SCALARS[inner]
        if not isinstance(value, accepted) or (inner is not bool and isinstance(value, bool)):
            raise ValueError(f"{key}: expected {what}, got {value!r}")
        return inner(value)
    if isinstance(inner, type) and not isinstance(value, inner):
        raise ValueError(f"{key}: expected {inner.__name__}, got {value!r}")
    return value


_SCALARS = {bool: (bool, "true or false"), int: (int, "an integer"), float: ((int, float), "a number"),
            str: (str, "a string"), dict: (dict, "a table")}
"""type -> (the TOML values it accepts, its name in an error)."""


def _type_name(tp) -> str:
    return getattr(tp, "__name__", str(tp))


# ---------------------------------------------------------------------------- dict / TOML


def from_dict(cls, data: dict, prefix: str = ""):
    """``cls`` from a dict as read from TOML: unknown keys, wrong types and the config's own
    refusals are ValueErrors naming the (dotted) key; missing keys keep their defaults."""
    if not isinstance(data, dict):
        raise ValueError(f"{prefix.rstrip('.') or cls.__name__}: expected a table, got {data!r}")
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise ValueError(f"unknown key{'s' if len(unknown) > 1 else ''} {', '.join(prefix + k for k in unknown)} "
                         f"({cls.__name__} has {', '.join(names)})")
    hints = _hints(cls)
    values = {k: _convert(hints[k], v, prefix + k) for k, v in data.items()}
    try:
        return cls(**values)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{prefix.rstrip('.') or cls.__name__}: {exc}") from None


def to_dict(config) -> dict:
    """The config as a dict of TOML values (tuples as lists, nested dataclasses as dicts; None kept)."""
    def plain(v):
        if dataclasses.is_dataclass(v):
            return {f.name: plain(getattr(v, f.name)) for f in dataclasses.fields(v)}
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        if isinstance(v, dict):
            return {str(k): plain(x) for k, x in v.items()}
        return v

    return plain(config)


def toml_value(v, key: str) -> str:
    """`v` (a TOML value: bool, number, string, list, table) as TOML text; ValueError naming `key` otherwise."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return ("inf" if v > 0 else "-inf") if math.isinf(v) else "nan" if math.isnan(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x, f"{key}[{i}]") for i, x in enumerate(v)) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {toml_value(x, f'{key}.{k}')}" for k, x in v.items() if x is not None) + "}"
    raise ValueError(f"{key}: {v!r} cannot be written to TOML")


def _toml_key(k: str) -> str:
    return k if k and all(c.isalnum() or c in "_-" for c in k) else json.dumps(k)


def to_toml(config, header: str = "") -> str:
    """TOML text of a config dataclass: each field under its docstring as a comment; nested
    dataclasses as ``[tables]``. A field left None is written as a comment (TOML has no null),
    which reads back as its default: ValueError for a None whose default is not None."""
    lines = [f"# {line}".rstrip() for line in header.splitlines()]

    def table(obj, path: str) -> None:
        docs = field_docs(type(obj))
        nested = []
        for f in dataclasses.fields(obj):
            key = f"{path}{f.name}"
            v = getattr(obj, f.name)
            if dataclasses.is_dataclass(v):
                nested.append((f.name, v))
                continue
            lines.extend(f"# {d}".rstrip() for d in docs.get(f.name, "").splitlines())
            if v is None:
                default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
                if default is not None:
                    raise ValueError(f"{key}: None cannot be written to TOML (its default is {default!r})")
                lines.append(f"# {f.name} = (none)")
            else:
                lines.append(f"{_toml_key(f.name)} = {toml_value(to_dict(v), key)}")
        for name, v in nested:
            lines.extend(["", f"[{path}{name}]"])
            table(v, f"{path}{name}.")

    table(config, "")
    return "\n".join(lines) + "\n"


def read_toml(path: str | Path) -> dict:
    """The TOML file `path` as a dict; ValueError naming the file if it is missing or not TOML."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"config file {p} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {p} is not TOML: {exc}") from None


def load(cls, path: str | Path, table: str | None = None):
    """``cls`` from the TOML file `path` (from its table `table` if given)."""
    data = read_toml(path)
    if table is not None:
        data = data.get(table, {})
    try:
        return from_dict(cls, data, prefix=f"{table}." if table else "")
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def dump(config, path: str | Path, header: str = "") -> Path:
    """Write `config` as TOML (see :func:`to_toml`); returns the path."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(to_toml(config, header))
    return p


# ---------------------------------------------------------------------------- overrides


def parse_value(text: str):
    """A ``--set`` value: a TOML value if it reads as one (``3``, ``true``, ``[1, 2]``,
    ``"a"``), else the text itself as a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def split_assignment(item: str) -> tuple[str, str]:
    """``"a.b=v"`` -> ``("a.b", "v")``; ValueError for anything without ``=`` or a key."""
    key, eq, text = item.partition("=")
    if not eq or not key.strip():
        raise ValueError(f"--set takes KEY=VALUE (e.g. runs=2, ppo.n_steps=64), got {item!r}")
    return key.strip().replace("-", "_"), text.strip()


def nest(flat: dict[str, object]) -> dict:
    """``{"a.b": 1}`` -> ``{"a": {"b": 1}}``."""
    out: dict = {}
    for key, value in flat.items():
        *heads, last = key.split(".")
        node = out
        for h in heads:
            node = node.setdefault(h, {})
            if not isinstance(node, dict):
                raise ValueError(f"{key}: {h} is not a table")
        node[last] = value
    return out


def merge(base: dict, extra: dict) -> dict:
    """`base` updated by `extra`, tables merged key by key."""
    out = dict(base)
    for k, v in extra.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def override(config, assignments: list[str]):
    """`config` with ``key.sub=value`` `assignments` applied (see :func:`parse_value`)."""
    flat = dict(split_assignment(a) for a in assignments)
    flat = {k: parse_value(v) for k, v in flat.items()}
    return from_dict(type(config), merge(to_dict_set(config), nest(flat)))


def to_dict_set(config) -> dict:
    """:func:`to_dict` without the None values (as a file holds them: absent)."""
    def prune(d):
        return {k: prune(v) if isinstance(v, dict) else v for k, v in d.items() if v is not None}

    return prune(to_dict(config))


# ---------------------------------------------------------------------------- command line


def _leaves(cls, prefix: str = ""):
    """(dotted key, type, default, doc) of every non-dataclass field, nested tables flattened."""
    docs, hints = field_docs(cls), _hints(cls)
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        tp = hints[f.name]
        default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
        inner, _ = _optional(tp)
        if dataclasses.is_dataclass(inner):
            yield from _leaves(inner, f"{prefix}{f.name}.")
        else:
            yield f"{prefix}{f.name}", tp, default, docs.get(f.name, "")


def _cli_parser(tp, key: str):
    """A function str -> value of type `tp` for one command-line word."""
    inner, nullable = _optional(tp)

    def parse(text: str):
        if nullable and text.lower() in ("none", "null"):
            return None
        if inner is int:
            return int(text)
        if inner is float:
            return float(text)
        return text

    parse.__name__ = _type_name(inner)
    return parse


def add_config_arguments(parser: argparse.ArgumentParser, cls, *, skip: tuple[str, ...] = ()) -> None:
    """Options generated from dataclass `cls` (``--field-name``; ``--table.field-name`` for a
    nested table; the field's docstring as help, its default shown) plus ``--config FILE``
    and ``--set KEY=VALUE``. Fields in `skip` (dotted keys) get no option (file and --set only;
    so do dict fields). Call it after any hand-written options, which it then lets the file
    and ``--set`` set too (see the module doc)."""
    extras = {}
    for action in parser._actions:  # hand-written options: mark "not given" to tell them from the file's
        if action.dest in ("help",) or not action.option_strings or action.default is argparse.SUPPRESS:
            continue
        extras[action.dest] = action
    for key, tp, default, doc in _leaves(cls):
        if key in skip:
            continue
        inner, nullable = _optional(tp)
        origin = typing.get_origin(inner)
        flag = "--" + key.replace("_", "-")
        shown = "" if default is dataclasses.MISSING else f" (default: {_shown(default)})"
        kw: dict = {"dest": key, "default": argparse.SUPPRESS, "help": (doc.replace("%", "%%") + shown).strip()}
        if origin is dict or inner is dict:
            continue
        if inner is bool:
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, **kw)
            continue
        if origin is typing.Literal:
            kw["choices"] = list(typing.get_args(inner))
        elif origin in (tuple, list):
            args = typing.get_args(inner)
            item = args[0] if args else str
            if typing.get_origin(item) is typing.Literal:
                kw["choices"] = list(typing.get_args(item))
            else:
                kw["type"] = _cli_parser(item, key)
            kw["nargs"] = len(args) if origin is tuple and args and args[-1] is not Ellipsis else "+"
        else:
            kw["type"] = _cli_parser(tp, key)
            if nullable:
                kw["metavar"] = f"{_type_name(inner).upper()}|none"
        parser.add_argument(flag, **kw)
    parser.add_argument("--config", metavar="FILE", default=None,
                        help="TOML file of these settings (keys as the options without '--', '-' as '_'; "
                             "a [table] for a dotted key); the options given here override it")
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="set_",
                        help="override one setting, e.g. --set runs=2 (repeatable; VALUE read as TOML, else as text)")
    for action in extras.values():
        action.default, action.real_default = _UNSET, action.default
    parser.set_defaults(_config_class=cls, _config_extras=extras, _config=None)


def _shown(default) -> str:
    if isinstance(default, tuple):
        return " ".join(str(v) for v in default) if default else "()"
    return str(default)


def config_from_args(args: argparse.Namespace, cls=None, table: str | None = None):
    """The config that parsed `args` ask for (parser made by :func:`add_config_arguments`):
    defaults, then the ``--config`` file (its table `table` if given, else the whole file),
    then the options given and ``--set``. The hand-written options it took over are set on
    `args` in place, from the file and ``--set`` where the command line did not give them.
    Every config value is also set on `args` (``args.out_dir``...) for code that reads them
    there. ValueError naming the key for anything wrong, or given twice."""
    if getattr(args, "_config", None) is not None:  # resolved once: a second call returns the same
        return args._config
    cls = cls or args._config_class
    extras: dict[str, argparse.Action] = getattr(args, "_config_extras", {})
    data: dict = {}
    if getattr(args, "config", None):
        data = read_toml(args.config)
        data = data.get(table, {}) if table is not None else {k: v for k, v in data.items() if k != RESERVED_TABLE}
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names - set(extras))
        if unknown:
            raise ValueError(f"{args.config}: unknown key{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} "
                             f"(known: {', '.join(sorted(names | set(extras)))})")
    given = {key: getattr(args, key) for key, *_ in _leaves(cls) if hasattr(args, key)}
    sets = {}
    for item in getattr(args, "set_", []) or []:
        key, text = split_assignment(item)
        if key in given or (key in extras and getattr(args, key, _UNSET) is not _UNSET):
            raise ValueError(f"{key} is given twice: as --{key.replace('_', '-')} and as --set {item}")
        if key in sets:
            raise ValueError(f"{key} is given twice with --set")
        sets[key] = parse_value(text)
    # hand-written options: command line > --set > file > their default
    file_extras = {k: data.pop(k) for k in list(data) if k in extras and k not in {f.name for f in dataclasses.fields(cls)}}
    set_extras = {k: sets.pop(k) for k in list(sets) if k in extras}
    for dest, action in extras.items():
        if getattr(args, dest, _UNSET) is not _UNSET:
            continue
        if dest in set_extras or dest in file_extras:
            value = set_extras.get(dest, file_extras.get(dest))
            setattr(args, dest, _action_value(action, value, dest))
        else:
            setattr(args, dest, action.real_default)
    flat_cli = {k: list(v) if isinstance(v, tuple) else v for k, v in given.items()}
    try:
        config = from_dict(cls, merge(merge(data, nest(flat_cli)), nest(sets)))
    except ValueError as exc:
        raise ValueError(f"{args.config}: {exc}" if getattr(args, "config", None) else str(exc)) from None
    for f in dataclasses.fields(config):
        setattr(args, f.name, getattr(config, f.name))
    args._config = config
    return config


def _action_value(action: argparse.Action, value, key: str):
    """`value` from a file or ``--set`` for a hand-written option, checked as argparse would."""
    def one(v):
        if action.type is not None and isinstance(v, str):
            try:
                v = action.type(v)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{key}: {v!r} is not valid ({exc})") from None
        elif action.type in (int, float) and isinstance(v, (int, float)) and not isinstance(v, bool):
            v = action.type(v)
        if action.choices is not None and v not in action.choices:
            raise ValueError(f"{key}: {v!r} is not one of {list(action.choices)}")
        return v

    if action.nargs in (0,) or isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
        if not isinstance(value, bool):
            raise ValueError(f"{key}: expected true or false, got {value!r}")
        return value
    if action.nargs in ("+", "*") or isinstance(action.nargs, int):
        if not isinstance(value, (list, tuple)):
            raise ValueError(f"{key}: expected a list, got {value!r}")
        return [one(v) for v in value]
    if isinstance(value, (dict, list)) and action.type is None:
        return json.dumps(value)  # a JSON settings option (e.g. --us-search-settings) given as a TOML table
    return one(value)
