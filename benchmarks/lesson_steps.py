"""How long each step of a bundled lesson takes to reach the page: from the click to its caption,
scene, layers and camera sent (`LessonGuide.sent_seconds`), and to its plan drawn (`seconds`).

    python benchmarks/lesson_steps.py [potential-fields] [--rounds 2] [--pause 1.0]

Serves the lesson's first scene with one headless Chromium tab (software WebGL: its frame time
is not counted, only the server's send time), applies every step in order `--rounds` times with
`--pause` seconds between steps (a lecturer's click comes after the last one is on screen), and
prints each step's worst figures and the load average.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from dapf.browser import Browser, free_port  # noqa: E402
from dapf.lesson import load_lesson  # noqa: E402
from dapf.server import App  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("lesson", nargs="?", default="potential-fields")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--pause", type=float, default=1.0)
    args = ap.parse_args()
    lesson = load_lesson(args.lesson)
    app = App(lesson.steps[0].scenario, port=free_port(), lesson=lesson)
    sent = [0.0] * len(lesson.steps)
    drawn = [0.0] * len(lesson.steps)
    try:
        with Browser() as browser:
            _, session = browser.open(app, 1280, 800)
            guide = app.guide_of(session)
            guide.wait(180)
            for _ in range(args.rounds):
                for k in range(len(lesson.steps)):
                    guide.go(k)
                    if not guide.wait(180):
                        raise SystemExit(f"step {k + 1} never finished")
                    sent[k], drawn[k] = max(sent[k], guide.sent_seconds), max(drawn[k], guide.seconds)
                    time.sleep(args.pause)
    finally:
        app.stop()
    for k, step in enumerate(lesson.steps):
        print(f"step {k + 1} ({step.scenario.name}, {step.view}): sent {sent[k]:.2f} s, plan drawn {drawn[k]:.2f} s")
    print(f"worst sent {max(sent):.2f} s over {args.rounds} rounds; load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
