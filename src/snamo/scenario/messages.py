"""Pydantic validation errors of a ``snamo/1`` file as messages a person can act on.

:func:`translate` turns one pydantic error into one :class:`~snamo.errors.Problem`
(path, message): the valid keys and the closest one for an unknown key, the shape of a
point or pose, why a string is not a number, the limit a number broke.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable
from typing import Any, get_args, get_origin

from pydantic import BaseModel

from snamo.errors import Problem
from snamo.scenario.limits import MAX_COORD
from snamo.scenario.schema import FORMAT, ScenarioFile
from snamo.scenario.yamlpos import YAML12_FLOAT, join_path


def loc_path(loc: Iterable[Any]) -> str:
    path = ""
    for k in loc:
        path = join_path(path, k)
    return path


def describe(v: Any) -> str:
    if v is None:
        return "nothing (null)"
    if isinstance(v, bool):
        return f"the boolean {str(v).lower()}"
    if isinstance(v, str):
        return f"the string {v!r}"
    if isinstance(v, int) and abs(v) >= 10**20:
        return f"a number of {len(str(abs(v)))} digits"
    if isinstance(v, int | float):
        return f"the number {v!r}"
    if isinstance(v, list):
        return f"a list of {len(v)} item{'s' if len(v) != 1 else ''}"
    if isinstance(v, dict):
        return "a mapping"
    return f"a {type(v).__name__}"


def _unwrap(tp: Any) -> Any:
    """Strip Annotated/Optional wrappers from a type."""
    while True:
        origin = get_origin(tp)
        args = [a for a in get_args(tp) if a is not type(None)]
        if origin is None or not args or origin is list:
            return tp
        tp = args[0]


def _model_at(loc: Iterable[Any]) -> type[BaseModel] | None:
    """The schema model that validates the value at ``loc``."""
    tp: Any = ScenarioFile
    for k in loc:
        tp = _unwrap(tp)
        if isinstance(k, int):
            if get_origin(tp) is not list:
                return None
            tp = get_args(tp)[0]
        elif isinstance(tp, type) and issubclass(tp, BaseModel):
            field = next(
                (f for n, f in tp.model_fields.items() if (f.alias or n) == k),
                None,
            )
            if field is None:
                return None
            tp = field.annotation
        else:
            return None
    tp = _unwrap(tp)
    return tp if isinstance(tp, type) and issubclass(tp, BaseModel) else None


def _keys_of(model: type[BaseModel]) -> list[str]:
    return [f.alias or n for n, f in model.model_fields.items()]


def _shape(loc: tuple[Any, ...]) -> str | None:
    """What a list at ``loc`` must look like, for points, poses and bounds."""
    last = loc[-1] if loc else None
    prev = loc[-2] if len(loc) >= 2 else None
    if isinstance(last, int) and prev == "polygon":
        return "a point of 2 numbers (x, y)"
    if last == "start" or (isinstance(last, int) and prev == "goals"):
        return "a pose of 3 numbers (x, y, yaw_deg)"
    if last == "bounds":
        return "4 numbers (xmin, ymin, xmax, ymax)"
    return None


_EXPECTED = {
    "float_type": "a number",
    "int_type": "an integer",
    "string_type": "a string",
    "bool_type": "true or false",
    "list_type": "a list",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
    "dict_type": "a mapping",
}

_HINTS = {
    "fov_deg": "; fov_deg is the full opening angle in degrees, in (0, 360]",
    "push_cost": "; a push of length L costs push_cost * L, so push_cost must be at least 1",
}


def _bound_text(op: str, limit: float) -> str:
    if op == ">" and limit == 0:
        return "must be positive"
    if op == ">=" and limit == 0:
        return "must not be negative"
    return f"must be {op} {limit:g}"


def _number_hint(value: str, quoted: bool) -> str:
    """Why a string that reads as a number is not one, or ``""``."""
    if not _is_number(value):
        return ""
    if quoted:
        return " (remove the quotes)"
    if YAML12_FLOAT.match(value) or re.fullmatch(r"[-+]?[0-9]+", value):
        return " (a string holding a number; give the number itself)"
    return (
        " (YAML does not read this spelling as a number: write digits with an optional "
        "dot and exponent, such as 1000.5 or 1.5e3)"
    )


def translate(err: Any, quoted: set[str] | frozenset[str] = frozenset()) -> Problem:
    """One pydantic error -> one :class:`Problem` with a human message.

    ``quoted`` holds the paths of the file's quoted scalars (for "remove the quotes")."""
    loc = tuple(err["loc"])
    typ = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    key = loc[-1] if loc else ""
    path = loc_path(loc)
    hint = _HINTS.get(key, "") if isinstance(key, str) else ""

    if typ == "missing":
        extra = " (use 'walls: []' for none)" if key == "walls" else ""
        return Problem(path, f"missing required key {key!r}{extra}")
    if typ == "extra_forbidden":
        model = _model_at(loc[:-1])
        valid = _keys_of(model) if model else []
        close = difflib.get_close_matches(str(key), valid, n=1)
        msg = f"unknown key {key!r}"
        if close:
            msg += f" (did you mean {close[0]!r}?)"
        if valid:
            msg += f"; valid keys here: {', '.join(valid)}"
        return Problem(path, msg)
    if typ == "invalid_key":
        return Problem(loc_path(loc[:-1]), f"keys must be strings, got {describe(key)}")
    if typ == "literal_error":
        choices = re.findall(r"'([^']*)'", str(ctx.get("expected", "")))
        if key == "format":
            return Problem(path, f"format must be exactly {FORMAT!r}, got {describe(value)}")
        msg = f"unknown value {value!r}; expected one of: {', '.join(choices)}"
        close = difflib.get_close_matches(str(value), choices, n=1)
        if close:
            msg += f" (did you mean {close[0]!r}?)"
        return Problem(path, msg)
    if typ == "float_type" and isinstance(value, int) and not isinstance(value, bool):
        return Problem(  # an int too large for a float
            path,
            f"{describe(value)} is out of range: numbers in a scenario must be within "
            f"±{MAX_COORD:g}",
        )
    if typ in _EXPECTED:
        expected = _shape(loc) if typ == "list_type" else None
        msg = f"wrong type: expected {expected or _EXPECTED[typ]}, got {describe(value)}"
        if typ in ("float_type", "int_type") and isinstance(value, str):
            msg += _number_hint(value, path in quoted)
        return Problem(path, msg)
    if typ in ("too_short", "too_long"):
        n = ctx.get("actual_length", len(value) if isinstance(value, list) else "?")
        shape = _shape(loc)
        if shape:
            return Problem(path, f"expected {shape}, got {n} value{'s' if n != 1 else ''}")
        if key == "goals":
            return Problem(path, "at least one goal is needed")
        if key == "robots" and typ == "too_short":
            return Problem(path, "at least one robot is needed")
        if key == "robots":
            return Problem(path, f"at most {ctx.get('max_length')} robots are allowed, got {n}")
        if typ == "too_short":
            return Problem(path, f"needs at least {ctx.get('min_length')} item(s), got {n}")
        return Problem(path, f"allows at most {ctx.get('max_length')} item(s), got {n}")
    if typ == "string_too_short":
        return Problem(path, "must not be empty")
    ops = {
        "greater_than": (">", "gt"),
        "greater_than_equal": (">=", "ge"),
        "less_than": ("<", "lt"),
        "less_than_equal": ("<=", "le"),
    }
    if typ in ops:
        op, name = ops[typ]
        got = describe(value) if isinstance(value, int) and abs(value) >= 10**20 else repr(value)
        return Problem(path, f"{key} {_bound_text(op, ctx[name])} (got {got}){hint}")
    if typ == "finite_number":
        spelled = {"inf": ".inf", "-inf": "-.inf", "nan": ".nan"}.get(repr(value), repr(value))
        return Problem(path, f"must be a finite number, got {spelled}")
    msg = str(err.get("msg", typ))
    return Problem(path, msg.removeprefix("Value error, "))


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True
