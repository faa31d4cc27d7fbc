"""Where a tab's scenarios come from, as plain functions: bundled, generated or uploaded, each
with the name the scenario choice gives it, and a loader's failure as one line of text."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from typing import Any

from dapf_core import (
    MapOptions,
    Scenario,
    ScenarioError,
    bundled_scenario,
    bundled_scenarios,
    dump_scenario,
    is_map_upload,
    load_scenario,
    parse_scenario,
    random_scenario,
    upload_scenario,
)

Loader = Callable[[], Scenario]
LOG_LIMIT = 20_000  # characters of a scenario written into a log line


def bundled(name: str) -> tuple[Loader, str | None]:
    """One of the bundled scenarios, by name (named by its own name in the choice)."""
    return (lambda: bundled_scenario(name)), None


def file_or_bundled(path: str) -> Scenario:
    """A command line's scenario: the file at `path`, else the bundled scenario of that name (so
    `dapf plan u_trap` works outside the source tree); ScenarioError when neither is."""
    if not os.path.exists(path) and path in bundled_scenarios():
        return bundled_scenario(path)
    return load_scenario(path)


def generated(obstacles: int, seed: int) -> tuple[Loader, str]:
    """A random scene in the paper's setting, and how the choice names it."""
    n, s = int(obstacles), int(seed)
    return (lambda: random_scenario(n, s)), f"random: {n} obstacles, seed {s}"


def uploaded(name: str, content: bytes, resolution: float = 1.0) -> tuple[Loader, str]:
    """A file sent by the browser, parsed in memory (only its base name is kept): a scenario
    JSON, or a map (`.map`, an image of cells of side `resolution`, a `.zip` of a ROS YAML and
    its image) with a start and goal chosen in its largest free part."""
    source = os.path.basename(name.replace("\\", "/")) or "upload"
    if is_map_upload(source):
        options = MapOptions(resolution=float(resolution))
        return (lambda: upload_scenario(source, content, options)), f"{source} (uploaded)"
    return (lambda: parse_scenario(content, source=source)), f"{source} (uploaded)"


def load(loader: Loader) -> Scenario | str:
    """The scenario `loader` returns, or the one line saying why it could not (never a traceback)."""
    try:
        return loader()
    except KeyError as exc:
        return str(exc.args[0])
    except (ScenarioError, ValueError, OverflowError, OSError) as exc:
        return str(exc)


def settings_for(scenario: Scenario, previous: Mapping[str, Any]) -> dict[str, Any]:
    """A loaded scenario's parameters: its file's, with the user's field preset unless it names one."""
    values = dict(scenario.params)
    values.setdefault("field", previous.get("field", "short"))
    return values


def log_text(scenario: Scenario) -> str:
    """A scenario on one log line (cut at LOG_LIMIT characters, saying so)."""
    text = dump_scenario(scenario).replace("\n", "")
    return text[:LOG_LIMIT] + (" [truncated]" if len(text) > LOG_LIMIT else "")
