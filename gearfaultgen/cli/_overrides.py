"""`--set key=value` (repeatable) and named operating-point flags: config overrides from the command line.

Each ``--set`` is a dotted config TOML key and a TOML literal (``mesh.accuracy_grade=5``,
``sensor.sensitivity_mv_per_g=10.0``, ``sensor.band_hz={low=0.0, high=4500.0}``, ``sensor.path="modal"``); a
bare word that is not a TOML literal is taken as a string (``sensor.path=modal``, the shell having removed the
quotes). They are applied with :meth:`GearboxConfig.with_overrides` (TOML units, the config's own checks), so an
unknown key is one line naming it and the valid keys of its table.
"""
from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["add_set_argument", "apply_overrides", "parse_sets"]

_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")
_BARE = re.compile(r"[A-Za-z_][A-Za-z0-9_.+-]*")


def add_set_argument(parser) -> None:
    parser.add_argument("--set", action="append", default=None, metavar="KEY=VALUE", dest="set",
                        help="override a config key (dotted TOML key, TOML value; repeatable), e.g. "
                             "--set mesh.accuracy_grade=5 --set sensor.sensitivity_mv_per_g=10")


def _literal(key: str, text: str) -> Any:
    from .._toml import tomllib

    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        if _BARE.fullmatch(text) and text not in ("true", "false"):
            return text
        raise ValueError(f"`--set {key}={text}`: the value is not a TOML literal (a number, true/false, a quoted "
                         "string, [a, list] or {an = inline table})") from None


def parse_sets(items: Sequence[str] | None) -> dict[str, Any]:
    """``["a.b=1", ...]`` -> ``{"a.b": 1, ...}`` (a later item for the same key wins); one-line ValueErrors."""
    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, text = item.partition("=")
        key, text = key.strip(), text.strip()
        if not sep or not _KEY.fullmatch(key) or not text:
            raise ValueError(f"`--set` needs KEY=VALUE with a dotted config key, e.g. mesh.accuracy_grade=5; got "
                             f"{item!r}")
        out[key] = _literal(key, text)
    return out


def apply_overrides(config, sets: Mapping[str, Any], named: Mapping[str, tuple[str, Any]] | None = None):
    """``config`` with the ``--set`` values and the named flags (config key -> (flag, value or None)) applied.

    A named flag and a ``--set`` of the same key are refused (one would silently win)."""
    from .._validation import ConfigError

    values = dict(sets)
    for key, (flag, value) in (named or {}).items():
        if value is None:
            continue
        if key in values:
            raise ValueError(f"`{flag}` and `--set {key}=...` both set {key}; pass one of them")
        values[key] = value
    if not values:
        return config
    try:
        return config.with_overrides(values)
    except ConfigError as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        flags = {k: f"`{f}`" for k, (f, v) in (named or {}).items() if v is not None}
        flags.update({k: f"`--set {k}={_show(v)}`" for k, v in sets.items()})
        where = next((flags[k] for k in flags if f"`{k}`" in first),
                     next((flags[k] for k in flags if f"`{k}." in first), "--set"))
        raise ConfigError(f"{where}: {first}") from None


def _show(value: Any) -> str:
    from .._toml import _toml_value

    try:
        return _toml_value(value)
    except Exception:  # noqa: BLE001 - only for the message
        return repr(value)
