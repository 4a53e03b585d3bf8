"""Writing TOML: the small part of it scene files use (`vkhatch view` saves scenes with it).

Top-level tables become `[name]` sections, lists of tables `[[name]]` sections; tables
below those are written inline. Floats are written with `repr`, so reading the text back
with `tomllib` gives the same numbers bit for bit.
"""

from __future__ import annotations

import json
import math
import re

BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _key(key: str) -> str:
    return key if BARE_KEY.fullmatch(key) else json.dumps(key)


def _value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"TOML scene files hold finite numbers only, got {value!r}")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # JSON's escapes (\" \\ \n \uXXXX ...) are TOML's basic-string escapes
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(str(k))} = {_value(v)}" for k, v in value.items()) + " }" if value else "{}"
    raise ValueError(f"cannot write {type(value).__name__} {value!r} as TOML")


def _is_table_list(value: object) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def _pairs(table: dict) -> list[str]:
    return [f"{_key(str(k))} = {_value(v)}" for k, v in table.items()]


def dumps(data: dict) -> str:
    """`data` (str keys; bool, int, float, str, list and dict values) as TOML text."""
    plain = {k: v for k, v in data.items() if not isinstance(v, dict) and not _is_table_list(v)}
    lines = _pairs(plain)
    for key, value in data.items():
        if isinstance(value, dict):
            lines += ["", f"[{_key(key)}]", *_pairs(value)]
        elif _is_table_list(value):
            for table in value:
                lines += ["", f"[[{_key(key)}]]", *_pairs(table)]
    return "\n".join(lines).lstrip("\n") + "\n"
