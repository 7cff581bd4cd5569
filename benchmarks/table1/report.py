"""Table I's outputs: the summary rows (rates with Wilson intervals beside the paper's), the
Markdown table with the paired tests, the bar chart, and ``write_outputs``, which writes them
with every attempt and the run's config."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
from pathlib import Path

import numpy as np

from bayesgrasp.benchmarks.table1.config import PAPER_POLICIES, SUCCESS_SCORE
from bayesgrasp.benchmarks.table1.result import Attempt, Table1Result
from bayesgrasp.core.formatting import pct
from bayesgrasp.core.outputs import atomic_path, atomic_write_text
from bayesgrasp.core.stats import wilson_interval


def _paper() -> dict:
    from bayesgrasp.core.paper import paper_table1

    return paper_table1()


def summary_rows(result: Table1Result) -> list[dict]:
    """One row per set, object and policy (plus the set average per policy)."""
    paper = _paper().get("objects", {})
    rows = []
    for set_name, names in result.objects.items():
        for p in result.config.policies:
            rates = []
            for obj in names:
                k, n = result.successes(set_name, p, obj)
                lo, hi = wilson_interval(k, n)
                rate = k / n if n else float("nan")
                rates.append(rate)
                rows.append(
                    {
                        "set": set_name,
                        "object": obj,
                        "policy": p,
                        "attempts": n,
                        "successes": k,
                        "rate": rate,
                        "wilson_low": lo,
                        "wilson_high": hi,
                        "paper_rate": paper.get(obj, {}).get(p, float("nan")) if p in PAPER_POLICIES else float("nan"),
                    }
                )
            k_all = sum(
                r["successes"] for r in rows if r["set"] == set_name and r["policy"] == p and r["object"] != "average"
            )
            n_all = sum(
                r["attempts"] for r in rows if r["set"] == set_name and r["policy"] == p and r["object"] != "average"
            )
            lo, hi = wilson_interval(k_all, n_all)
            rows.append(
                {
                    "set": set_name,
                    "object": "average",
                    "policy": p,
                    "attempts": n_all,
                    "successes": k_all,
                    "rate": float(np.nanmean(rates)) if rates else float("nan"),
                    "wilson_low": lo,
                    "wilson_high": hi,
                    "paper_rate": _paper().get("averages", {}).get(set_name, {}).get(p, float("nan"))
                    if p in PAPER_POLICIES
                    else float("nan"),
                }
            )
    return rows


def markdown_table(result: Table1Result) -> str:
    rows = summary_rows(result)
    pols = result.config.policies
    lines = []
    for set_name in result.objects:
        lines.append(
            f"### {set_name} objects ({result.config.attempts_per_object} attempts per object and policy; success = score > {SUCCESS_SCORE})\n"
        )
        head = ["object"] + [f"{p} % [95 % CI]" for p in pols]
        if "bayesian" in pols and "vision_based" in pols:
            head += ["improvement (bayes / vision - 1)", "paper vision %", "paper bayesian %", "paper improvement"]
        lines.append("| " + " | ".join(head) + " |")
        lines.append("|" + "---|" * len(head))
        for obj in list(result.objects[set_name]) + ["average"]:
            r = {
                p: next(x for x in rows if x["set"] == set_name and x["object"] == obj and x["policy"] == p)
                for p in pols
            }
            cells = [obj if obj != "average" else "**average**"]
            for p in pols:
                x = r[p]
                cells.append(f"{pct(x['rate'])} [{pct(x['wilson_low'])}-{pct(x['wilson_high'])}] (n={x['attempts']})")
            if "bayesian" in pols and "vision_based" in pols:
                b, vb = r["bayesian"]["rate"], r["vision_based"]["rate"]
                imp = (b / vb - 1) if np.isfinite(b) and np.isfinite(vb) and vb > 0 else float("nan")
                pb, pv = r["bayesian"]["paper_rate"], r["vision_based"]["paper_rate"]
                pimp = (pb / pv - 1) if np.isfinite(pb) and np.isfinite(pv) and pv > 0 else float("nan")
                mark = "" if not np.isfinite(imp) or imp > 0 else " (no gain)"
                cells += [
                    "-" if not np.isfinite(imp) else f"{100 * imp:+.0f} %{mark}",
                    pct(pv),
                    pct(pb),
                    "-" if not np.isfinite(pimp) else f"{100 * pimp:+.0f} %",
                ]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        if result.config.targeted:
            lines.append(
                f"Targeted attempts: every attempt counts for its scene's target object. "
                f"Scenes: {result.scenes_used.get(set_name, 0)}."
            )
        else:
            misses = {p: result.misses(set_name, p) for p in pols}
            lines.append(
                "Attempts with nothing between the fingers and no object within "
                f"{result.config.miss_radius_px:g} px (not attributed): "
                + ", ".join(f"{p} {m}" for p, m in misses.items())
                + f". Scenes: {result.scenes_used.get(set_name, 0)}."
            )
        tests = [t for t in result.paired_tests() if t.set_name == set_name]
        if tests:
            lines.append("")
            lines.append(
                "Paired test (McNemar's exact test on the scenes where both policies made a valid attempt; "
                "every policy saw the same scenes):"
            )
            lines.append("")
            lines += [f"- {t.line()}" for t in tests]
            lines.append("")
            lines.append(
                "Tactile headroom (what a stability label can win at most: the baseline's attempts that held "
                "the target but slipped or fell):"
            )
            lines.append("")
            lines += [f"- {t.headroom_line()}" for t in tests if t.policy == "bayesian"] or [
                f"- {tests[0].headroom_line()}"
            ]
        short = {k: v for k, v in result.shortfall.items() if k.startswith(set_name + "/")}
        if short:
            lines.append(
                "Shortfall (objects a policy did not reach N attempts on before the scene limit): "
                + "; ".join(f"{k}: {v}" for k, v in short.items())
            )
        lines.append("")
    return "\n".join(lines)


def bar_chart(result: Table1Result, path: Path) -> None:
    from matplotlib.figure import Figure

    rows = summary_rows(result)
    pols = result.config.policies
    sets = list(result.objects)
    fig = Figure(figsize=(12, 3.6 * len(sets)))
    axes = fig.subplots(len(sets), 1, squeeze=False)
    colours = {
        "vision_based": "#9e9e9e",
        "bayesian": "#1f77b4",
        "bayesian_best": "#17becf",
        "random": "#d62728",
        "heuristic": "#ff7f0e",
        "oracle": "#2ca02c",
    }
    for ax, set_name in zip(axes[:, 0], sets):
        objs = list(result.objects[set_name]) + ["average"]
        x = np.arange(len(objs))
        w = 0.8 / len(pols)
        for j, p in enumerate(pols):
            r = [next(x for x in rows if x["set"] == set_name and x["object"] == o and x["policy"] == p) for o in objs]
            rate = np.array([q["rate"] for q in r])
            lo = rate - np.array([q["wilson_low"] for q in r])
            hi = np.array([q["wilson_high"] for q in r]) - rate
            ax.bar(x + (j - (len(pols) - 1) / 2) * w, rate, w, yerr=[lo, hi], capsize=2, label=p, color=colours.get(p))
            if p in PAPER_POLICIES:
                pr = np.array([q["paper_rate"] for q in r])
                ax.scatter(
                    x + (j - (len(pols) - 1) / 2) * w,
                    pr,
                    marker="_",
                    s=200,
                    color="k",
                    zorder=3,
                    label="paper" if j == 0 else None,
                )
        ax.set_xticks(x, objs, rotation=20)
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("success rate (score > 0.85)")
        ax.set_title(f"Table I in simulation: {set_name} objects (bars: 95 % Wilson intervals; black ticks: paper)")
        ax.legend(ncol=len(pols) + 1, fontsize=8, loc="upper left")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)


TITLE = "Table I in simulation"
"""The heading of table1.md (the reproduce report puts ``sections`` under its own)."""


def sections(result: Table1Result) -> str:
    """table1.md without its heading: the tables and tests per set, then where the attempts go."""
    from bayesgrasp.benchmarks import attempt_outcomes

    return markdown_table(result) + "\n" + attempt_outcomes.markdown(result.attempts)


def write_outputs(result: Table1Result, out_dir: Path, extra: dict | None = None) -> dict[str, Path]:
    """Write table1.csv/.md/.png, table1_attempts.csv, table1_config.json, table1_paired.json,
    table1_outcomes.png (where the attempts go, ``benchmarks.attempt_outcomes``) and
    table1_result.json (``Table1Result.to_json``: what a later stage reads back with
    ``Table1Result.from_json``) into ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {
        k: out_dir / f"table1{k}"
        for k in (
            ".csv",
            ".md",
            ".png",
            "_attempts.csv",
            "_config.json",
            "_paired.json",
            "_outcomes.png",
            "_result.json",
        )
    }
    atomic_write_text(paths["_result.json"], result.to_json())
    atomic_write_text(paths["_paired.json"], json.dumps([t.to_dict() for t in result.paired_tests()], indent=2))
    rows = summary_rows(result)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(paths[".csv"], buf.getvalue())
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=[f.name for f in dataclasses.fields(Attempt)])
    w.writeheader()
    w.writerows(dataclasses.asdict(a) for a in result.attempts)
    atomic_write_text(paths["_attempts.csv"], buf.getvalue())
    from bayesgrasp.benchmarks import attempt_outcomes

    atomic_write_text(
        paths[".md"],
        f"# {TITLE}\n\n" + sections(result),
    )
    bar_chart(result, paths[".png"])
    attempt_outcomes.plot(result.attempts, paths["_outcomes.png"])
    from bayesgrasp.core.provenance import float_path, package_versions

    meta = {
        "config": result.config.to_dict(),
        "objects": result.objects,
        "scenes_used": result.scenes_used,
        "shortfall": result.shortfall,
        "package_versions": package_versions(),
        "float_path": float_path(),
        **(extra or {}),
    }
    atomic_write_text(paths["_config.json"], json.dumps(meta, indent=2))
    return paths
