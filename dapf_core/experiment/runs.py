"""The benchmark's CSV of runs: one row per scene and planner, appended as scenes finish."""

from __future__ import annotations

import csv
from pathlib import Path

COLUMNS = ["scene", "n", "seed", "planner", "found", "length", "seconds", "local_minima", "grid", "field", "clearance"]
CSV_NAME, REPORT_NAME = "runs.csv", "report.md"


def read_runs(path: Path) -> list[dict]:
    """The CSV's rows (numbers parsed); a missing file is an empty run."""
    if not path.exists():
        return []
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        row["n"] = int(row["n"])
        row["seed"] = int(row["seed"])
        row["found"] = row["found"] == "1"
        row["length"] = float(row["length"]) if row["length"] else None
        row["seconds"] = float(row["seconds"])
        row["local_minima"] = int(row["local_minima"]) if row["local_minima"] else None
        row["clearance"] = float(row["clearance"]) if row.get("clearance") else None
    return rows
