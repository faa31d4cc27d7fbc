"""The bundled scenarios: the repository's static_scenarios/, shipped as package data.

In a wheel they are the package `dapf_core.static_scenarios` (mapped from the top-level
folder by pyproject.toml); in a source checkout run without installing, the folder itself.
"""

from __future__ import annotations

from importlib import resources
from importlib.abc import Traversable
from pathlib import Path

from .scenario import Scenario, parse_scenario

DEFAULT_SCENARIO = "u_trap"
_PACKAGE = "dapf_core.static_scenarios"


def _folder() -> Traversable:
    try:
        return resources.files(_PACKAGE)
    except ModuleNotFoundError:  # a checkout on sys.path, not installed
        return Path(__file__).resolve().parents[2] / "static_scenarios"


def bundled_scenarios() -> dict[str, Traversable]:
    """Name -> file of every bundled scenario, sorted by name."""
    files = [f for f in _folder().iterdir() if f.name.endswith(".json") and f.is_file()]
    return {f.name[: -len(".json")]: f for f in sorted(files, key=lambda f: f.name)}


def bundled_scenario(name: str = DEFAULT_SCENARIO) -> Scenario:
    """Load one bundled scenario by name (raises KeyError naming the known ones)."""
    files = bundled_scenarios()
    if name not in files:
        raise KeyError(f"no bundled scenario {name!r} (known: {', '.join(files)})")
    return parse_scenario(files[name].read_bytes(), source=f"{name}.json")
