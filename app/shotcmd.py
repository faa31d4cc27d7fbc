"""`dapf shot`: its options checked, then the renders (screenshot.py; slides.py for a lesson).

Imported by the CLI only after the arguments are parsed. Machine output (the files written)
goes to stdout alone, everything else to stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import os
import sys

from .cli import error, missing_extra
from .plancmd import radius_problem


def shot(args: argparse.Namespace) -> int:
    problem = missing_extra("shot")
    if problem:
        return error(problem)
    animated = args.replay
    args.width = args.width or (960 if animated else 1280)  # an animation renders every frame: smaller by default
    args.height = args.height or (600 if animated else 800)
    if not (16 <= args.width <= 8192 and 16 <= args.height <= 8192):
        return error(f"--width/--height: each between 16 and 8192, got {args.width} x {args.height}")
    problem = radius_problem(args)
    if problem:
        return error(problem)
    if args.browser:
        os.environ["DAPF_CHROMIUM"] = args.browser
    from dapf_core import ScenarioError, load_scenario, with_robot_radius

    from .browser import browser_problem
    from .layers import check as check_layers
    from .screenshot import Replay, plan_shots, render

    if args.lesson is not None:
        return shot_lesson(args)
    if not args.scenarios:
        return error("SCENARIO: give at least one scenario file (or --lesson NAME|FILE)")
    replay, problem = replay_options(args)
    if problem:
        return error(problem)
    try:
        layers = check_layers([x.strip() for x in args.layers.split(",") if x.strip()]) if args.layers else None
        cameras = [c.strip() for c in (args.camera or "oblique").split(",") if c.strip()]
        scenarios = [with_robot_radius(load_scenario(path), args.robot_radius, source=path) for path in args.scenarios]
        shots = plan_shots(scenarios, cameras, args.output, Replay(**replay) if replay is not None else None)
    except ScenarioError as exc:
        return error(str(exc))
    except ValueError as exc:  # an option: "layers: ..." or "--camera: ..."
        return error(str(exc) if str(exc).startswith("--") else f"--{exc}")
    problem = browser_problem()
    if problem:
        return error(f"cannot take screenshots: {problem}")
    return _written(lambda progress: render(shots, args.width, args.height, layers=layers, panel=args.panel,
                                            progress=progress))


def shot_lesson(args: argparse.Namespace) -> int:
    """`dapf shot --lesson`: the lesson's steps (or --step K) as PNGs; its steps set camera and layers."""
    from .browser import browser_problem
    from .lesson import LessonError, load_lesson
    from .slides import render_lesson, slide_paths

    for flag, value in (("SCENARIO", args.scenarios), ("--camera", args.camera), ("--layers", args.layers),
                        ("--replay", args.replay), ("--frames", args.frames), ("--fps", args.fps),
                        ("--hold", args.hold)):
        if value:
            return error(f"{flag}: not with --lesson (each step says its scenario, view, layers and replay)")
    try:
        lesson = load_lesson(args.lesson)
    except LessonError as exc:
        return error(str(exc))
    n = len(lesson.steps)
    if args.step is not None and not 1 <= args.step <= n:
        return error(f"--step: a step of the lesson {lesson.name}, 1 to {n}, got {args.step}")
    steps = [args.step - 1] if args.step is not None else list(range(n))
    if len(steps) > 1 and args.output.lower().endswith(".png"):
        return error(f"-o: {n} steps need a directory (DIR/), got {args.output!r}")
    problem = browser_problem()
    if problem:
        return error(f"cannot take screenshots: {problem}")
    return _written(lambda progress: render_lesson(lesson, slide_paths(lesson, args.output, steps), steps, args.width,
                                                   args.height, panel=args.panel, progress=progress))


def _written(run) -> int:
    """Run a render (`run(progress)` -> the files written), print each file on stdout; one line on error."""
    from .browser import BrowserMissing

    try:
        with contextlib.redirect_stdout(sys.stderr):  # viser's own messages are not machine output
            written = run(lambda line: print(line, file=sys.stderr, flush=True))
    except BrowserMissing as exc:
        return error(f"cannot take screenshots: {exc}")
    except (TimeoutError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for path in written:
        print(path, flush=True)
    return 0


def replay_options(args: argparse.Namespace) -> tuple[dict | None, str | None]:
    """The replay options as Replay's fields (None: a still shot), or the problem with them."""
    suffix = os.path.splitext(args.output)[1].lower()
    if args.replay and args.step is not None:
        return None, "--step: renders one step as a PNG; leave out --replay"
    if not args.replay:
        for flag, value in (("--frames", args.frames), ("--fps", args.fps), ("--hold", args.hold)):
            if value is not None:
                return None, f"{flag}: only with --replay"
        if args.step is None:
            return None, None
        if args.step < 0:
            return None, f"--step: a step of the replay, 0 or more, got {args.step}"
        if suffix not in ("", ".png") and not args.output.endswith("/"):
            return None, f"-o: --step writes a PNG: name it .png, got {args.output!r}"
        return {"step": args.step}, None
    frames, fps = args.frames if args.frames is not None else 24, args.fps if args.fps is not None else 6.0
    if not (2 <= frames <= 2000):
        return None, f"--frames: between 2 and 2000, got {frames}"
    if not (0.5 <= fps <= 60):
        return None, f"--fps: between 0.5 and 60, got {fps}"
    hold = args.hold if args.hold is not None else 2.0
    if not (0.0 <= hold <= 60):
        return None, f"--hold: seconds from 0 to 60, got {hold}"
    if suffix not in (".gif", ".mp4") and not args.output.endswith("/") and "{" not in args.output:
        return None, f"-o: --replay writes an animation: name it .gif or .mp4, got {args.output!r}"
    if suffix == ".mp4" and not (importlib.util.find_spec("imageio") and importlib.util.find_spec("imageio_ffmpeg")):
        return None, "-o: an .mp4 needs imageio and imageio-ffmpeg (pip install imageio-ffmpeg); .gif needs nothing more"
    return {"frames": frames, "fps": fps, "hold": hold}, None
