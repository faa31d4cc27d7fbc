"""The paper's introduction as a table: per method, success at its budget, length over the
optimum, time, clearance, and what the method guarantees; computed from the bench's rows."""

from __future__ import annotations

import math
import statistics

# What each method promises, by planner name: (complete, optimal in length).
GUARANTEES: dict[str, tuple[str, str]] = {
    "dapf": ("yes, at its grid (the paper's claim)", "no"),
    "pruned": ("yes, at its grid (the paper's claim)", "no"),
    "tight": ("yes, at its grid (the paper's claim)", "no"),
    "vg": ("yes", "yes"),
    "classic": ("no (stalls in local minima)", "no"),
    "prm_star": ("probabilistically", "asymptotically"),
    "rrt_star": ("probabilistically", "asymptotically"),
    "informed_rrt_star": ("probabilistically", "asymptotically"),
    "voronoi": ("yes, at its boundary sampling", "no: greatest clearance"),
}


def verdict(name: str) -> str:
    """complete / optimal / both / neither, for a finite run of the method."""
    complete, optimal = GUARANTEES.get(name, ("no", "no"))
    sure_complete, sure_optimal = complete.startswith("yes"), optimal == "yes"
    if sure_complete and sure_optimal:
        return "complete and optimal"
    return "complete" if sure_complete else "optimal" if sure_optimal else "neither (at a finite budget)" \
        if complete == "probabilistically" else "neither"


def _mean(values: list[float]) -> float:
    return statistics.fmean(values) if values else math.nan


def methods_summary(rows: list[dict], order: list[str]) -> dict[str, dict]:
    """Per planner of `order` present in `rows`: runs, found, mean length / VG (scenes where both
    found one), mean seconds, mean clearance of its paths (rows that carry one)."""
    optimum = {r["scene"]: r["length"] for r in rows if r["planner"] == "vg" and r["found"]}
    out = {}
    for name in order:
        group = [r for r in rows if r["planner"] == name]
        if not group:
            continue
        found = [r for r in group if r["found"]]
        out[name] = {
            "runs": len(group), "found": len(found),
            "ratio": _mean([r["length"] / optimum[r["scene"]] for r in found if optimum.get(r["scene"])]),
            "seconds": _mean([r["seconds"] for r in group]),
            "clearance": _mean([r["clearance"] for r in found if r.get("clearance") is not None]),
        }
    return out


def methods_markdown(rows: list[dict], order: list[str]) -> list[str]:
    """The report's section comparing the methods (Markdown lines)."""
    summary = methods_summary(rows, order)
    if not summary:
        return []

    def f(x: float, digits: int) -> str:
        return "-" if math.isnan(x) else f"{x:.{digits}f}"

    lines = [
        "## The methods of the paper's introduction, measured",
        "",
        "On the same scenes: success at each method's budget (sampling planners: their time budget;",
        "the others: no limit), mean length over the VG's optimum, mean time, mean clearance (least",
        "distance of the path to any obstacle or the bounds), and what the method guarantees. The",
        "sampling planners' lengths are their raw paths' (`dapf plan --json` also gives the simplified).",
        "",
        "| method | found / runs | length / optimum | seconds | clearance | complete | optimal | verdict |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, s in summary.items():
        complete, optimal = GUARANTEES.get(name, ("?", "?"))
        lines.append(f"| {name} | {s['found']}/{s['runs']} | {f(s['ratio'], 4)} | {f(s['seconds'], 4)} | "
                     f"{f(s['clearance'], 2)} | {complete} | {optimal} | {verdict(name)} |")
    return [*lines, ""]
