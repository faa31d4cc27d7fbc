"""Load: N real websocket clients drag their start markers at once; the server's figures.

    python benchmarks/load_sessions.py [--sessions 20] [--seconds 10] [--scenario static_scenarios/paper_n50.json]

Clients speak viser's protocol (tests/loadtest.py); all on 127.0.0.1. Prints sessions held,
events sent and handled, re-plans, errors, HTTP responsiveness during the drags and memory.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from dapf_core.scenarios.scenario import load_scenario  # noqa: E402
from tests.loadtest import run_load  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sessions", type=int, default=20)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--scenario", default=str(Path(__file__).resolve().parent.parent / "static_scenarios" / "paper_n50.json"))
    args = ap.parse_args()
    r = run_load(load_scenario(args.scenario), args.sessions, args.seconds)
    for key, value in r.items():
        print(f"{key:>32}: {value if not isinstance(value, float) else round(value, 1)}")


if __name__ == "__main__":
    main()
