"""The benchmark's report from its CSV alone: the paper's Tables 1-3 beside ours, success
rates, the classic field's contrast, and plots in the style of Figs. 6-9."""

from __future__ import annotations

import math
import statistics
from pathlib import Path

from ..run.planners import all_names
from .methods import methods_markdown
from .runs import CSV_NAME, REPORT_NAME, read_runs

PLOTS = ("fig6_time.png", "fig7_length.png", "fig8_pruned_length.png", "fig9_pruning.png")

# The paper's Tables 1-3 (100 scenes per count, 750 x 750): seconds min/avg/max and mean lengths.
PAPER_TIME = {
    50: {"dapf": (0.32, 0.34, 0.39), "vg": (1.54, 1.58, 1.76)},
    100: {"dapf": (0.96, 0.99, 1.04), "vg": (7.73, 7.82, 8.30)},
    150: {"dapf": (2.18, 2.25, 2.42), "vg": (17.22, 17.39, 17.78)},
    200: {"dapf": (6.05, 6.15, 6.43), "vg": (30.93, 31.23, 32.25)},
}
PAPER_LENGTH = {50: (1214.7, 1065.2), 100: (1195.4, 1070.5), 150: (1209.5, 1076.0), 200: (1208.4, 1094.0)}  # DAPF, VG
PAPER_PRUNED = {50: 1099.1, 100: 1121.4, 150: 1127.2, 200: 1129.8}


def _group(rows: list[dict]) -> dict[tuple[int, str], list[dict]]:
    groups: dict[tuple[int, str], list[dict]] = {}
    for row in rows:
        groups.setdefault((row["n"], row["planner"]), []).append(row)
    return groups


def summarize(rows: list[dict]) -> dict[tuple[int, str], dict]:
    """Per (N, planner): runs, successes, min/avg/max seconds and length, mean ratio to VG."""
    vg_length = {r["scene"]: r["length"] for r in rows if r["planner"] == "vg" and r["found"]}
    out = {}
    for key, group in sorted(_group(rows).items()):
        found = [r for r in group if r["found"]]
        secs = [r["seconds"] for r in group]
        lengths = [r["length"] for r in found]
        ratios = [r["length"] / vg_length[r["scene"]] for r in found if vg_length.get(r["scene"])]
        minima = [r["local_minima"] for r in group if r["local_minima"] is not None]
        out[key] = {
            "runs": len(group), "found": len(found),
            "time": (min(secs), statistics.fmean(secs), max(secs)),
            "length": (min(lengths), statistics.fmean(lengths), max(lengths)) if lengths else (math.nan,) * 3,
            "ratio": (statistics.fmean(ratios), max(ratios)) if ratios else (math.nan, math.nan),
            "minima": statistics.fmean(minima) if minima else None,
        }
    return out


def _f(x: float | None, digits: int = 3) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def report_markdown(rows: list[dict]) -> str:
    """The Markdown report: the paper's Tables 1-3 with ours beside them, and success rates."""
    s = summarize(rows)
    counts = sorted({n for n, _ in s})
    fields = sorted({r["field"] for r in rows})
    per_count = {n: s.get((n, "vg"), {}).get("runs", 0) for n in counts}
    lines = [
        "# DAPF benchmark: the paper's experiment",
        "",
        f"{len({r['scene'] for r in rows})} random scenes (750 x 750, squares of side 10-30), field preset "
        f"`{', '.join(fields)}`; scenes per obstacle count: "
        + ", ".join(f"N={n}: {per_count[n]}" for n in counts) + ". Paper: 100 scenes per count, "
        "MATLAB on a 2019 PC; our times are this machine's, in-process. Computed from `runs.csv`.",
        "",
        "## Table 1: computation time (s)",
        "",
        "| N | planner | min | avg | max | paper min | paper avg | paper max |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for n in counts:
        for planner in ("dapf", "pruned", "tight", "vg"):
            if (n, planner) not in s:
                continue
            t = s[(n, planner)]["time"]
            paper_time = PAPER_TIME.get(n, {}).get(planner, (None,) * 3)
            lines.append(f"| {n} | {planner} | {_f(t[0], 4)} | {_f(t[1], 4)} | {_f(t[2], 4)} | "
                         + " | ".join(_f(p, 2) for p in paper_time) + " |")
    lines += [
        "",
        "DAPF's time is field + descent (including the free space it needs); `pruned` and `tight` are",
        "each step alone; VG includes building its free space.",
        "",
        "## Table 2: path lengths without pruning",
        "",
        "| N | planner | min | avg | max | avg / VG | worst / VG | paper avg | local minima (avg) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for n in counts:
        for planner, paper_index in (("dapf", 0), ("vg", 1)):
            if (n, planner) not in s:
                continue
            v = s[(n, planner)]
            paper = PAPER_LENGTH.get(n, (None, None))[paper_index]
            lines.append(f"| {n} | {planner} | {_f(v['length'][0], 1)} | {_f(v['length'][1], 1)} | {_f(v['length'][2], 1)} | "
                         f"{_f(v['ratio'][0], 4)} | {_f(v['ratio'][1], 4)} | {_f(paper, 1)} | {_f(v['minima'], 2)} |")
    lines += [
        "",
        "## Table 3: pruned path lengths",
        "",
        "| N | planner | min | avg | max | avg / VG | worst / VG | paper avg |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for n in counts:
        for planner in ("pruned", "tight", "vg"):
            if (n, planner) not in s:
                continue
            v = s[(n, planner)]
            paper = PAPER_PRUNED.get(n) if planner == "pruned" else (PAPER_LENGTH.get(n, (None, None))[1] if planner == "vg" else None)
            lines.append(f"| {n} | {planner} | {_f(v['length'][0], 1)} | {_f(v['length'][1], 1)} | {_f(v['length'][2], 1)} | "
                         f"{_f(v['ratio'][0], 4)} | {_f(v['ratio'][1], 4)} | {_f(paper, 1)} |")
    names = [p for p in all_names() if any((n, p) in s for n in counts)]  # the planners the rows hold
    lines += [
        "",
        "## Success rate (found / runs)",
        "",
        "| N | " + " | ".join(names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for n in counts:
        cells = [f"{s[(n, p)]['found']}/{s[(n, p)]['runs']}" if (n, p) in s else "-" for p in names]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    lines += ["", "The paper reports that DAPF never failed.", ""]
    lines += classic_contrast(rows)
    lines += methods_markdown(rows, names)
    lines += ["## Plots", ""] + [f"![{name}]({name})" for name in PLOTS] + [""]
    return "\n".join(lines)


def contrast(rows: list[dict]) -> dict[int, dict[str, int]]:
    """Per N, scene by scene: how often DAPF and the classic field found a path, and where one
    found it and the other did not (scenes with both planners' rows only)."""
    by_scene: dict[tuple[int, str], dict[str, bool]] = {}
    for row in rows:
        if row["planner"] in ("dapf", "classic"):
            by_scene.setdefault((row["n"], row["scene"]), {})[row["planner"]] = row["found"]
    out: dict[int, dict[str, int]] = {}
    for (n, _), found in sorted(by_scene.items()):
        if len(found) < 2:
            continue
        c = out.setdefault(n, {"scenes": 0, "dapf": 0, "classic": 0, "only_dapf": 0, "only_classic": 0})
        c["scenes"] += 1
        c["dapf"] += found["dapf"]
        c["classic"] += found["classic"]
        c["only_dapf"] += found["dapf"] and not found["classic"]
        c["only_classic"] += found["classic"] and not found["dapf"]
    return out


def classic_contrast(rows: list[dict]) -> list[str]:
    """The report's section on DAPF beside the classic potential field (no lines without classic rows)."""
    counts = contrast(rows)
    if not counts:
        return []
    lines = [
        "## DAPF beside the classic potential field",
        "",
        "The classic field descends the same potential on the same grid with no memory and stops at",
        "the first local minimum; DAPF's memory (it fills the basin and spills over) and its portals",
        "through necks narrower than the grid are the whole difference.",
        "",
        "| N | scenes | DAPF found | classic found | classic stalled, DAPF found | DAPF failed, classic found |",
        "|---|---|---|---|---|---|",
    ]
    for n, c in counts.items():
        lines.append(f"| {n} | {c['scenes']} | {c['dapf']} | {c['classic']} | {c['only_dapf']} | {c['only_classic']} |")
    verdict = ("DAPF found a path on every scene where the classic field did"
               if all(c["only_classic"] == 0 for c in counts.values())
               else "DAPF failed on some scene where the classic field found a path (last column)")
    stalled = sum(c["only_dapf"] for c in counts.values())
    scenes = "scene" if stalled == 1 else "scenes"
    return [*lines, "", f"{verdict}; the classic field stalled on {stalled} {scenes} DAPF solved.", ""]


def write_plots(rows: list[dict], out: Path) -> list[Path]:
    """Figs. 6-9 in the paper's style: min/avg/max against N, per planner."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = summarize(rows)
    counts = sorted({n for n, _ in s})

    def series(planner, what):
        return [[s[(n, planner)][what][k] if (n, planner) in s else math.nan for n in counts] for k in range(3)]

    def band(ax, planner, what, title, ylabel):
        lo, avg, hi = series(planner, what)
        ax.plot(counts, hi, "r-o", ms=3, label="max")
        ax.plot(counts, avg, "g-o", ms=3, label="average")
        ax.plot(counts, lo, "b-o", ms=3, label="min")
        ax.set(title=title, xlabel="number of obstacles", ylabel=ylabel)
        ax.grid(alpha=0.3)
        ax.legend()

    written = []
    specs = [
        (PLOTS[0], [("dapf", "time", "(a) DAPF", "computation time (s)"), ("vg", "time", "(b) VG", "computation time (s)")]),
        (PLOTS[1], [("dapf", "length", "(a) DAPF", "path length"), ("vg", "length", "(b) VG", "path length")]),
        (PLOTS[2], [("pruned", "length", "(a) DAPF with path pruning", "path length"), ("vg", "length", "(b) VG", "path length")]),
    ]
    for name, panels in specs:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
        for ax, (planner, what, title, ylabel) in zip(axes, panels):
            band(ax, planner, what, title, ylabel)
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        written.append(out / name)
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    for planner, style in (("dapf", "r-o"), ("pruned", "-o"), ("tight", "k--"), ("vg", "b-s")):
        ax.plot(counts, series(planner, "length")[1], style, ms=3, label={"dapf": "DAPF", "pruned": "DAPF pruned",
                                                                           "tight": "DAPF tight", "vg": "VG"}[planner])
    ax.set(title="Average path length with and without pruning", xlabel="number of obstacles", ylabel="path length")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.savefig(out / PLOTS[3], dpi=110)
    plt.close(fig)
    written.append(out / PLOTS[3])
    return written


def write_outputs(out: Path) -> None:
    """Report and plots from the CSV in `out` (nothing to write when it has no rows)."""
    rows = read_runs(out / CSV_NAME)
    if not rows:
        return
    (out / REPORT_NAME).write_text(report_markdown(rows))
    write_plots(rows, out)
