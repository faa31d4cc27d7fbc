"""Lessons: an ordered list of steps a lecturer advances, each a scene, a view, layers and a caption.

A lesson file is JSON::

    {"name": "potential-fields", "title": "Why potential fields get stuck, and how DAPF escapes",
     "steps": [{"scenario": "u_trap", "view": "plan", "layers": ["surface", "classic"],
                "params": {"descents": 1}, "replay": {"phase": "start", "at": 0.6},
                "caption": "One or two sentences, as the lecturer would say them."}]}

A step's `scenario` is a bundled name, an inline scenario object, or a seeded family scene
(`{"family": "dense", "seed": 3, "n": 200}`); `view` a camera preset (default oblique);
`layers` the layers shown (default: the app's defaults); `params` planner parameters laid
over the scenario's own; `replay` where the method's replay stands (a phase and how far into
it, 0 to 1). Loading checks everything and raises LessonError, one line naming the step and
the field. `lesson_to_dict` writes the same format back: parse(dump(l)) == l.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from importlib.abc import Traversable
from pathlib import Path
from typing import Any

from dapf_core import (
    FAMILIES,
    ParameterError,
    Scenario,
    ScenarioError,
    bundled_scenario,
    bundled_scenarios,
    check_parameter,
    family_scene,
    scenario_from_dict,
    strict_json,
)

from .layers import check as check_layers
from .style import check_camera

MAX_LESSON_BYTES = 4_000_000
MAX_STEPS = 100
MAX_CAPTION = 400
REPLAY_PHASES = ("classic", "start", "goal", "prune", "tighten", "done")
_STEP_KEYS = ("scenario", "view", "layers", "params", "replay", "caption")


class LessonError(ValueError):
    """A lesson is invalid: str() is the one line '<source>: <where>: <problem>'."""

    def __init__(self, source: str, where: str, problem: str) -> None:
        super().__init__(source, where, problem)
        self.source, self.where, self.problem = source, where, problem

    def __str__(self) -> str:
        return f"{self.source}: {self.where}: {self.problem}"


@dataclass(frozen=True)
class ReplayMark:
    """Where a step's replay stands: `phase` (REPLAY_PHASES) and the share of it done (0 to 1)."""

    phase: str
    at: float = 1.0


@dataclass(frozen=True)
class LessonStep:
    """One step: the scenario (as written: a name, a family spec or inline) and what is shown."""

    scenario_spec: Any  # str | dict: written back as given
    scenario: Scenario  # resolved, with `params` laid over its own
    caption: str
    view: str = "oblique"
    layers: tuple[str, ...] | None = None  # None: the app's default layers
    params: tuple[tuple[str, Any], ...] = ()
    replay: ReplayMark | None = None


@dataclass(frozen=True)
class Lesson:
    name: str
    title: str
    steps: tuple[LessonStep, ...]


def parse_lesson(text: str | bytes, source: str = "lesson") -> Lesson:
    """Strict JSON text -> Lesson, or LessonError naming the step and field."""
    try:
        doc = strict_json(text, source, MAX_LESSON_BYTES)
    except ScenarioError as exc:
        raise LessonError(source, exc.field, exc.problem) from None
    return lesson_from_dict(doc, source)


def lesson_from_dict(doc: Any, source: str = "lesson") -> Lesson:
    if not isinstance(doc, dict):
        raise LessonError(source, "file", "expected a JSON object with name, title and steps")
    unknown = sorted(set(doc) - {"name", "title", "steps"})
    if unknown:
        raise LessonError(source, unknown[0], "unknown key (known: name, title, steps)")
    name = _text(doc.get("name", Path(source).stem), source, "name", 100)
    title = _text(doc.get("title", name), source, "title", 200)
    steps = doc.get("steps")
    if not isinstance(steps, list) or not steps:
        raise LessonError(source, "steps", "expected a non-empty list of steps")
    if len(steps) > MAX_STEPS:
        raise LessonError(source, "steps", f"{len(steps)} steps exceed the limit {MAX_STEPS}")
    return Lesson(name, title, tuple(_step(step, source, f"steps[{k}]") for k, step in enumerate(steps)))


def _step(doc: Any, source: str, where: str) -> LessonStep:
    if not isinstance(doc, dict):
        raise LessonError(source, where, "expected an object")
    unknown = sorted(set(doc) - set(_STEP_KEYS))
    if unknown:
        raise LessonError(source, f"{where}.{unknown[0]}", f"unknown key (known: {', '.join(_STEP_KEYS)})")
    if "caption" not in doc or "scenario" not in doc:
        raise LessonError(source, where, "a step needs a scenario and a caption")
    caption = _text(doc["caption"], source, f"{where}.caption", MAX_CAPTION)
    try:
        view = check_camera(doc.get("view", "oblique")) if isinstance(doc.get("view", "oblique"), str) else None
    except ValueError as exc:
        raise LessonError(source, f"{where}.view", str(exc).split(": ", 1)[1]) from None
    if view is None:
        raise LessonError(source, f"{where}.view", "expected a camera preset name")
    layers = None
    if doc.get("layers") is not None:
        if not isinstance(doc["layers"], list) or not all(isinstance(n, str) for n in doc["layers"]):
            raise LessonError(source, f"{where}.layers", "expected a list of layer names")
        try:
            layers = tuple(check_layers(doc["layers"]))
        except ValueError as exc:
            raise LessonError(source, f"{where}.layers", str(exc).split(": ", 1)[1]) from None
    params = _params(doc.get("params", {}), source, f"{where}.params")
    scenario = _scenario(doc["scenario"], source, f"{where}.scenario")
    if params:
        scenario = scenario.with_changes(params={**scenario.params, **dict(params)})
    return LessonStep(doc["scenario"], scenario, caption, view, layers, params, _replay(doc.get("replay"), source, where))


def _text(value: Any, source: str, where: str, limit: int) -> str:
    if not isinstance(value, str) or not value.strip():
        raise LessonError(source, where, "expected a non-empty string")
    if len(value) > limit:
        raise LessonError(source, where, f"{len(value)} characters exceed the limit {limit}")
    return value


def _params(value: Any, source: str, where: str) -> tuple[tuple[str, Any], ...]:
    if not isinstance(value, dict):
        raise LessonError(source, where, "expected an object of planner parameters")
    out = []
    for key, item in value.items():
        try:
            out.append((key, check_parameter(key, item)))
        except ParameterError as exc:
            raise LessonError(source, f"{where}.{key}", exc.problem) from None
    return tuple(out)


def _scenario(spec: Any, source: str, where: str) -> Scenario:
    if isinstance(spec, str):
        if spec not in bundled_scenarios():
            raise LessonError(source, where, f"no bundled scenario {spec!r} (known: {', '.join(bundled_scenarios())})")
        return bundled_scenario(spec)
    if isinstance(spec, dict) and "family" in spec:
        extra = sorted(set(spec) - {"family", "seed", "n"})
        if extra:
            raise LessonError(source, f"{where}.{extra[0]}", "unknown key (known: family, seed, n)")
        if spec["family"] not in FAMILIES:
            raise LessonError(source, f"{where}.family", f"unknown family {spec['family']!r} (known: {', '.join(FAMILIES)})")
        for key in ("seed", "n"):
            value = spec.get(key, 0 if key == "seed" else None)
            if value is not None and (isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 2000):
                raise LessonError(source, f"{where}.{key}", "expected a whole number from 0 to 2000")
        try:
            return family_scene(spec["family"], spec.get("seed", 0), spec.get("n"))
        except ValueError as exc:
            raise LessonError(source, where, str(exc)) from None
    if isinstance(spec, dict):
        try:
            return scenario_from_dict(spec, source=f"{source} {where}")
        except ScenarioError as exc:
            raise LessonError(source, f"{where}.{exc.field}", exc.problem) from None
    raise LessonError(source, where, "expected a bundled scenario's name, a family scene or an inline scenario")


def _replay(value: Any, source: str, where: str) -> ReplayMark | None:
    if value is None:
        return None
    if not isinstance(value, dict) or set(value) - {"phase", "at"} or value.get("phase") not in REPLAY_PHASES:
        raise LessonError(source, f"{where}.replay", f"expected {{\"phase\": one of {', '.join(REPLAY_PHASES)}, \"at\": 0..1}}")
    at = value.get("at", 1.0)
    if isinstance(at, bool) or not isinstance(at, (int, float)) or not 0.0 <= float(at) <= 1.0:
        raise LessonError(source, f"{where}.replay.at", "expected a number from 0 to 1")
    return ReplayMark(value["phase"], float(at))


def lesson_to_dict(lesson: Lesson) -> dict[str, Any]:
    """The lesson as its JSON document (scenarios as they were given: names stay names)."""
    steps = []
    for step in lesson.steps:
        doc: dict[str, Any] = {"scenario": step.scenario_spec, "view": step.view}
        if step.layers is not None:
            doc["layers"] = list(step.layers)
        if step.params:
            doc["params"] = dict(step.params)
        if step.replay is not None:
            doc["replay"] = {"phase": step.replay.phase, "at": step.replay.at}
        doc["caption"] = step.caption
        steps.append(doc)
    return {"name": lesson.name, "title": lesson.title, "steps": steps}


def dump_lesson(lesson: Lesson) -> str:
    return json.dumps(lesson_to_dict(lesson), indent=1) + "\n"


def _lesson_folder() -> Traversable:
    try:
        return resources.files("dapf") / "lessons"
    except ModuleNotFoundError:  # a checkout on sys.path, not installed
        return Path(__file__).resolve().parent / "lessons"


def bundled_lessons() -> dict[str, Traversable]:
    """Name -> file of every bundled lesson, sorted by name."""
    files = [f for f in _lesson_folder().iterdir() if f.name.endswith(".json") and f.is_file()]
    return {f.name[: -len(".json")]: f for f in sorted(files, key=lambda f: f.name)}


def load_lesson(name_or_path: str) -> Lesson:
    """A bundled lesson by name, or a lesson file by path; LessonError when neither is valid."""
    bundled = bundled_lessons()
    if name_or_path in bundled:
        return parse_lesson(bundled[name_or_path].read_bytes(), source=f"{name_or_path}.json")
    path = Path(name_or_path)
    if not path.is_file():
        raise LessonError(name_or_path, "lesson", f"no such file, and no bundled lesson of that name (known: {', '.join(bundled)})")
    try:
        data = path.read_bytes() if path.stat().st_size <= MAX_LESSON_BYTES else None
    except OSError as exc:
        raise LessonError(path.name, "file", exc.strerror or "cannot be read") from None
    if data is None:
        raise LessonError(path.name, "file", f"larger than the limit {MAX_LESSON_BYTES} bytes")
    return parse_lesson(data, source=path.name)
