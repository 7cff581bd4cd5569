"""Where Table I's attempts go (issue 21): per set and policy, how many attempts succeeded, held the
target and then slipped or fell, closed on nothing, lifted a neighbour, or were invalid, and why
the invalid ones were; as rows, a markdown table and a stacked bar plot.

Only a held target that slipped or fell can be won back by a stability label (the tactile
headroom); empty closes and neighbours are localisation failures both learned policies share.
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

from bayesgrasp.core.constants import FALLING_MAX_SCORE

OUTCOMES = ("success", "slipped", "fell", "not lifted", "empty close", "neighbour", "invalid")
"""The outcome of an attempt, in the order of the table and the bars."""

COLOURS = {
    "success": "#2ca02c",
    "slipped": "#ff7f0e",
    "fell": "#d62728",
    "not lifted": "#8c564b",
    "empty close": "#bdbdbd",
    "neighbour": "#9467bd",
    "invalid": "#000000",
}


def outcome(a) -> str:
    """The outcome of one attempt (a ``benchmarks.table1.Attempt``), one of ``OUTCOMES``:
    success (score > 0.85 on its object); for the others, by what was between the pads once
    closed: the target held then slipped (score in (0.5, 0.85]), held then fell ((0, 0.5]),
    closed on it but not lifted (score 0), nothing (empty close), another object (neighbour)."""
    if not a.valid:
        return "invalid"
    if a.success:
        return "success"
    if not a.grasped_object:
        return "empty close"
    if a.grasped_object != a.object_name:
        return "neighbour"
    if a.score > FALLING_MAX_SCORE:
        return "slipped"
    if a.score > 0:
        return "fell"
    return "not lifted"


def invalid_reason(note: str) -> str:
    """An invalid attempt's reason with its numbers and poses taken out, so that reasons group:
    'object speed exceeds 10 m/s during close', 'planning failed: inverse kinematics ...'."""
    text = re.sub(r"\[[^\]]*\]", "[...]", note or "unknown")
    text = re.sub(r"\d+(\.\d+)?", "N", text)
    return text.strip()


def outcome_rows(attempts) -> list[dict]:
    """One row per (set, policy): n and the count and share of each outcome."""
    groups: dict[tuple[str, str], Counter] = {}
    for a in attempts:
        groups.setdefault((a.set_name, a.policy), Counter())[outcome(a)] += 1
    rows = []
    for (set_name, policy), c in groups.items():
        n = sum(c.values())
        rows.append(
            {
                "set": set_name,
                "policy": policy,
                "attempts": n,
                **{k: c[k] for k in OUTCOMES},
                **{f"{k} %": 100.0 * c[k] / n for k in OUTCOMES},
            }
        )
    return rows


def invalid_reasons(attempts) -> Counter:
    """Invalid attempts per (grouped) reason."""
    return Counter(invalid_reason(a.note) for a in attempts if not a.valid)


def markdown(attempts) -> str:
    """The outcome table per set (shares of all attempts, valid or not) and the invalid reasons."""
    rows = outcome_rows(attempts)
    lines = [
        "### Where the attempts go",
        "",
        "Share of each policy's attempts (all of them, invalid included); slipped / fell: the target was "
        "held after the lift and slipped (score in (0.5, 0.85]) or fell ((0, 0.5]) in the shakes, what a "
        "stability label can win back; empty close / neighbour: nothing or another object between the pads.",
        "",
        "| set | policy | attempts | " + " | ".join(OUTCOMES) + " |",
        "|---|---|---|" + "---|" * len(OUTCOMES),
    ]
    for r in rows:
        cells = [r["set"], r["policy"], str(r["attempts"])] + [f"{r[f'{k} %']:.0f} % ({r[k]})" for k in OUTCOMES]
        lines.append("| " + " | ".join(cells) + " |")
    reasons = invalid_reasons(attempts)
    n = len(list(attempts))
    total = sum(reasons.values())
    lines += ["", f"Invalid attempts: {total} of {n} ({100.0 * total / max(n, 1):.1f} %)" + (":" if total else ".")]
    lines += [f"- {count} x {reason}" for reason, count in reasons.most_common()]
    return "\n".join(lines) + "\n"


def plot(attempts, path: Path) -> None:
    """Stacked bars of ``OUTCOMES`` per set and policy (shares of the attempts)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = outcome_rows(attempts)
    sets = sorted({r["set"] for r in rows}, key=lambda s: (s != "known", s))
    fig = Figure(figsize=(10, 3.2 * max(1, len(sets))))
    FigureCanvasAgg(fig)
    for i, set_name in enumerate(sets):
        ax = fig.add_subplot(len(sets), 1, i + 1)
        rs = [r for r in rows if r["set"] == set_name]
        left = [0.0] * len(rs)
        for k in OUTCOMES:
            vals = [r[f"{k} %"] for r in rs]
            ax.barh([r["policy"] for r in rs], vals, left=left, color=COLOURS[k], label=k)
            left = [a + b for a, b in zip(left, vals)]
        ax.set_xlim(0, 100)
        ax.set_xlabel("share of attempts [%]")
        ax.set_title(f"{set_name} set: where the attempts go")
        ax.invert_yaxis()
        if i == 0:
            ax.legend(ncol=len(OUTCOMES), fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.12))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
