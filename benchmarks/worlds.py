"""Table I across worlds (issue 21, beyond the paper): where prior tactile knowledge can pay, and
whether it does.

For each named world (``sim/worlds.py``) the whole experiment runs in that world, one results
folder each (``OUT/<world>/``, the ``reproduce`` pipeline with the preset's sizes: dataset,
networks trained on it, metric benchmark, Table I with the networks, all in that world; stages are
reused as ``reproduce`` reuses them). From each world's paired tests (``table1/table1_paired.json``)
the benchmark collects, per set: the tactile *headroom* (the vision baseline's paired scenes that
held the target but slipped or fell: the most a stability label can win back) and Bayesian Grasp
minus the vision baseline (success rates on the same scenes) with its McNemar p. Outputs in OUT:
``worlds.md`` (the table), ``worlds.json`` (the rows, the preset, the seed, the worlds' configs,
package versions) and ``worlds.png`` (gain against headroom, one point per world and set; the
diagonal is the most a label can win).

    python -m bayesgrasp.benchmarks.worlds --worlds text,paper,harsh --preset quick --out results/worlds

``--from WORLD=DIR`` (repeatable) takes that world's rows from a results folder made before by
``bayesgrasp reproduce --world WORLD`` (on another machine of a cluster, say) instead of running it;
the folder's ``reproduce_config.json`` must name the same world, preset and seed, and
``worlds.json`` records the folder and its stage keys (which hash the code that made each stage),
so a table assembled from several runs says where each row came from.

The quick preset takes 15-35 minutes per world on 2 cores (the ``paper`` and ``harsh`` worlds
simulate at 1 ms steps); ``--preset tiny`` checks the whole chain in a few minutes (its Table I
has one attempt per object: its figures say nothing).
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

POLICY, AGAINST = "bayesian", "vision_based"
DEFAULT_WORLDS = ("text", "paper", "harsh")


def parse_worlds(text: str) -> tuple[str, ...]:
    """World names from ``a,b,c`` (each checked; at least one, no repeats)."""
    from bayesgrasp.core.errors import InputError
    from bayesgrasp.sim.worlds import check_world_name

    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise InputError(f"--worlds needs at least one world name, got {text!r}")
    if len(set(names)) != len(names):
        raise InputError(f"--worlds names a world twice: {text!r}")
    return tuple(check_world_name(n) for n in names)


def world_rows(world: str, paired: list[dict]) -> list[dict]:
    """The rows of one world: per set, headroom and Bayesian Grasp minus the vision baseline."""
    rows = []
    for t in paired:
        if t["policy"] != POLICY or t["against"] != AGAINST:
            continue
        rows.append(
            {
                "world": world,
                "set": t["set_name"],
                "n_pairs": t["n_pairs"],
                "headroom": t["headroom"],
                "rate_bayesian": t["rate_policy"],
                "rate_vision": t["rate_against"],
                "gain": t["rate_policy"] - t["rate_against"],
                "only_bayesian": t["only_policy"],
                "only_vision": t["only_against"],
                "p_value": t["p_value"],
                "verdict": t["verdict"],
            }
        )
    return rows


def parse_from(items: list[str], worlds: tuple[str, ...]) -> dict[str, Path]:
    """``{world: folder}`` of the ``--from WORLD=DIR`` items (each world among ``worlds``, once)."""
    from bayesgrasp.core.errors import InputError

    out: dict[str, Path] = {}
    for item in items:
        world, sep, folder = item.partition("=")
        if not sep or not world or not folder:
            raise InputError(f"--from must be WORLD=DIR, got {item!r}")
        if world not in worlds:
            raise InputError(f"--from {item}: world {world!r} is not among --worlds ({','.join(worlds)})")
        if world in out:
            raise InputError(f"--from names world {world!r} twice")
        out[world] = Path(folder)
    return out


def read_world(world: str, folder: Path, preset_name: str, seed: int) -> tuple[list[dict], dict]:
    """The rows of a results folder made before, and where they came from; refused unless its
    ``reproduce_config.json`` names ``world``, ``preset_name`` and ``seed`` and its Table I is there."""
    from bayesgrasp.core.errors import InputError

    cfg_file, paired = folder / "reproduce_config.json", folder / "table1" / "table1_paired.json"
    if not cfg_file.is_file() or not paired.is_file():
        raise InputError(
            f"--from {world}={folder}: not a finished reproduce folder (reproduce_config.json and table1/)"
        )
    cfg = json.loads(cfg_file.read_text())
    made = (cfg["preset"]["world"], cfg["preset"]["name"], cfg["seed"])
    if made != (world, preset_name, seed):
        raise InputError(
            f"--from {world}={folder}: made with world {made[0]!r}, preset {made[1]!r}, seed {made[2]}; "
            f"this run is world {world!r}, preset {preset_name!r}, seed {seed}"
        )
    source = {"folder": str(folder), "stage_keys": cfg.get("stage_keys", {}), "version": cfg.get("bayesgrasp_version")}
    return world_rows(world, json.loads(paired.read_text())), source


def markdown(rows: list[dict], preset: str, seed: int, sources: dict[str, dict] | None = None) -> str:
    from bayesgrasp.core.formatting import pct

    lines = [
        f"# Table I across worlds (preset `{preset}`, seed {seed})",
        "",
        "Per world, the dataset, the networks and Table I ran in that world. *headroom*: the vision "
        "baseline's paired scenes that held the target but slipped or fell (the most a stability label "
        "can win back); *gain*: Bayesian Grasp minus the vision baseline on the same scenes; McNemar exact p.",
        "",
        "| world | set | paired scenes | headroom | vision % | bayesian % | gain [points] | p | verdict |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['world']} | {r['set']} | {r['n_pairs']} | {pct(r['headroom'])} % | {pct(r['rate_vision'])} | "
            f"{pct(r['rate_bayesian'])} | {100 * r['gain']:+.0f} | {r['p_value']:.3g} | {r['verdict']} |"
        )
    for w, src in (sources or {}).items():
        if src.get("folder"):
            lines.append(f"\n{w}: read from {src['folder']} (table1 stage key {src['stage_keys'].get('table1', '-')})")
    return "\n".join(lines) + "\n"


def plot(rows: list[dict], path: Path) -> None:
    """Gain against headroom [points], one marker per world, filled for known, open for novel."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.6, 4.4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    worlds = list(dict.fromkeys(r["world"] for r in rows))
    markers = "osD^v<>"
    top = max([100 * r["headroom"] for r in rows] + [10.0]) * 1.1
    ax.plot([0, top], [0, top], color="0.6", lw=1, ls="--", label="the most a label can win")
    ax.axhline(0, color="0.3", lw=0.8)
    for i, w in enumerate(worlds):
        for r in (r for r in rows if r["world"] == w):
            known = r["set"] == "known"
            ax.plot(
                100 * r["headroom"],
                100 * r["gain"],
                marker=markers[i % len(markers)],
                ms=8,
                color=f"C{i}",
                mfc=f"C{i}" if known else "none",
                ls="none",
                label=f"{w}, {r['set']} (p={r['p_value']:.2g})",
            )
    ax.set_xlim(0, top)
    ax.set_xlabel("tactile headroom [% of paired scenes]")
    ax.set_ylabel("Bayesian Grasp minus vision [points]")
    ax.set_title("Table I across worlds")
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def run_worlds(
    worlds: tuple[str, ...],
    preset_name: str,
    seed: int,
    out: Path,
    force: bool = False,
    log=print,
    made_before: dict[str, tuple[list[dict], dict]] | None = None,
) -> tuple[list[dict], dict[str, dict]]:
    """Run the pipeline in each world into ``out/<world>``, or take its rows from
    ``made_before[world]`` (``read_world``'s rows and source of a folder made before); return the
    rows (``world_rows``) and per world where they came from."""
    from bayesgrasp.benchmarks.reproduce import Pipeline, preset

    base = preset(preset_name)
    made_before = made_before or {}
    rows, sources = [], {}
    for w in worlds:
        if w in made_before:
            got, sources[w] = made_before[w]
            log(f"worlds: {w} read from {sources[w]['folder']}")
            rows += got
            continue
        log(f"worlds: {w} ({preset_name} preset) into {out / w}")
        Pipeline(out / w, dataclasses.replace(base, world=w), seed, force, log=log).run()
        rows += world_rows(w, json.loads((out / w / "table1" / "table1_paired.json").read_text()))
        keys = json.loads((out / w / "reproduce_config.json").read_text()).get("stage_keys", {})
        sources[w] = {"folder": None, "stage_keys": keys}
    return rows, sources


def main(argv: list[str] | None = None) -> int:
    from bayesgrasp.core.errors import check_count
    from bayesgrasp.core.options import HelpFormatter, Parser, run_guarded
    from bayesgrasp.core.outputs import OutputFolders, atomic_write_text, check_dir
    from bayesgrasp.core.provenance import package_versions

    p = Parser(prog="python -m bayesgrasp.benchmarks.worlds", description=__doc__, formatter_class=HelpFormatter)
    p.add_argument(
        "--worlds",
        default=",".join(DEFAULT_WORLDS),
        metavar="A,B,...",
        help=f"comma-separated world names (default: {','.join(DEFAULT_WORLDS)})",
    )
    p.add_argument("--preset", default="quick", metavar="NAME", help="reproduce preset of every world (default: quick)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="master seed, >= 0 (default: 0)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (one subfolder per world)")
    p.add_argument("--force", action="store_true", help="rerun every stage, even when its inputs are unchanged")
    p.add_argument(
        "--from",
        dest="made_before",
        action="append",
        default=[],
        metavar="WORLD=DIR",
        help="take WORLD's rows from a finished 'bayesgrasp reproduce --world WORLD' folder instead of running it "
        "(repeatable; same preset and seed)",
    )
    args = p.parse_args(argv)

    def body() -> int:
        import bayesgrasp.learning  # noqa: F401 - every world trains: without the learn extra, say so first
        from bayesgrasp.benchmarks.reproduce import preset
        from bayesgrasp.sim.worlds import get_world

        worlds = parse_worlds(args.worlds)
        preset(args.preset)
        check_count("--seed", args.seed, 0, 2**63 - 1)
        made_before = {  # each folder read once, refused before the output folder is made
            w: read_world(w, folder, args.preset, args.seed)
            for w, folder in parse_from(args.made_before, worlds).items()
        }
        with OutputFolders() as folders:
            out = check_dir(args.out, "--out", folders)
            rows, sources = run_worlds(worlds, args.preset, args.seed, out, args.force, made_before=made_before)
            doc = {
                "preset": args.preset,
                "seed": args.seed,
                "worlds": {w: get_world(w).to_dict() for w in worlds},
                "sources": sources,
                "rows": rows,
                "package_versions": package_versions(),
            }
            plot(rows, out / "worlds.png")
            atomic_write_text(out / "worlds.json", json.dumps(doc, indent=1) + "\n")
            text = markdown(rows, args.preset, args.seed, sources)
            atomic_write_text(out / "worlds.md", text + "\n![gain against headroom](worlds.png)\n")
        print(text)
        return 0

    return run_guarded("worlds", body)


if __name__ == "__main__":
    sys.exit(main())
