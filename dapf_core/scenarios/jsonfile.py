"""Strict JSON decoding for every file format here: UTF-8, no NaN/Infinity, no duplicate keys, a size limit."""

from __future__ import annotations

import json
from typing import Any

from .errors import fail

MAX_FILE_BYTES = 2_000_000


def strict_json(text: str | bytes, source: str, max_bytes: int = MAX_FILE_BYTES) -> Any:
    """Decode a JSON document strictly (UTF-8, no NaN/Infinity, no duplicate keys, at most
    `max_bytes`), or raise ScenarioError(source, "file", why): what every file format here reads."""
    if isinstance(text, bytes):
        if len(text) > max_bytes:
            raise fail(source, "file", f"{len(text)} bytes exceed the limit {max_bytes}")
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise fail(source, "file", f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    if len(text) > max_bytes:
        raise fail(source, "file", f"{len(text)} characters exceed the limit {max_bytes}")
    if not text.strip():
        raise fail(source, "file", "empty file")

    def reject_constant(name: str) -> None:
        raise ValueError(f"{name} is not valid JSON")

    def no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in pairs:
            if key in out:
                raise ValueError(f"duplicate key {key!r}")
            out[key] = value
        return out

    try:
        doc = json.loads(text, parse_constant=reject_constant, object_pairs_hook=no_duplicates)
    except json.JSONDecodeError as exc:
        raise fail(source, "file", f"not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})") from None
    except RecursionError:
        raise fail(source, "file", "JSON nested too deeply") from None
    except ValueError as exc:  # NaN/Infinity constants, duplicate keys, oversized integers
        raise fail(source, "file", f"not valid JSON ({str(exc).splitlines()[0]})") from None
    return doc
