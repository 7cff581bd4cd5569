"""How much tactile experience the prior needs (issue 22, beyond the paper): in-window top-1 and
Table I success of the SCG (Bayesian Grasp) and of the vision baseline against the number of
labelled grasps.

One dataset of the largest size is simulated (the known objects, the world's sampler, the
preset's 10 grasps per scene; ``datagen``); each smaller size is its first scenes
(``VPTData.first_scenes``: the plan interleaves the objects and seeds every scene by its index,
so the first 5k scenes *are* the dataset of k scenes per object made alone; the 1,500-grasp cut
of seed 0 is the quick preset's dataset row for row). So the sizes are nested and differ only in
how much was seen. At each size the three networks (GRE, SCG, vision) are trained on the known
split as the quick preset trains them (``Preset.train_config``; the same seed), then

- **in-window top-1** (``candidate_ceiling.score_bank``, no simulation): on a candidate bank per
  object set (every one of the 54 candidates of one GRE window per scene simulated; scenes of the
  ceiling's own seed domain, never a dataset's or Table I's), how often each network's most
  probable candidate succeeds (``scg_top`` is what Bayesian Grasp executes, ``vision_top`` the
  vision baseline, ``product_top`` the two combined), against ``best`` (any candidate: the
  ceiling), and how often the top candidate *holds* the target in the windows where any
  candidate does (issue 22's 90 % target); the windows are the bank's (its GRE's), so only the
  ranking inside them changes with the size;
- **Table I** (``--table1-attempts N``, 0 skips it): the learned policies with that size's
  networks on Table I's scenes (its seed domain), success per set and the paired test of
  Bayesian Grasp against the vision baseline.

    python -m bayesgrasp.benchmarks.data_scaling --sizes 1500,3000,6000 --table1-attempts 10 \\
        --out results/data_scaling

Banks: ``--bank-known FILE --bank-novel FILE`` (``candidate_ceiling``'s ``bank.npz``) rank banks
simulated before; without them the banks are simulated once with the smallest size's networks
(``--bank-scenes`` scenes per set, 3.5-6 s a scene on 2 cores) into ``OUT/banks/``.

Writes ``data_scaling.json`` (config, seed, per-size rows, package versions, float path),
``data_scaling.md`` (the table) and ``data_scaling.png`` (top-1 and Table I success against
size) in OUT, and per size ``OUT/n<size>/`` (the trainings' folders, Table I's outputs, the
row). A size whose inputs are unchanged (dataset config, training config, banks, Table I
config) is read back instead of run again, so an interrupted run resumes where it stopped.

Cost on the 2-core development machine, paper world: the dataset about 0.25 s a grasp (6,000:
25 minutes), each size's three trainings 1-6 minutes, Table I about 0.25 s an attempt.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

from bayesgrasp.core.errors import InputError, check_count
from bayesgrasp.core.options import ConfigOptions, HelpFormatter, Parser, option, run_guarded

PROG = "python -m bayesgrasp.benchmarks.data_scaling"
GRASPS_PER_SCENE = 10  # the presets' (Preset.grasps_per_scene)
N_KNOWN = 5
STEP = GRASPS_PER_SCENE * N_KNOWN
"""Sizes come in whole rounds of scenes: one scene of each known object (50 grasps)."""
NETWORKS = ("gre", "scg", "vision")
SETS = ("known", "novel")
TOP = ("scg_top", "vision_top", "product_top")
HELD = ("slippery", "stable")


def parse_sizes(text: str) -> tuple[int, ...]:
    """Sizes from ``a,b,c`` (grasps before the 180 deg copies)."""
    try:
        sizes = tuple(int(s) for s in str(text).split(","))
    except ValueError:
        raise InputError(f"--sizes takes comma-separated whole numbers of grasps, got {text!r}") from None
    return sizes


@dataclasses.dataclass(frozen=True)
class ScalingConfig:
    """What one run does; saved with its output."""

    sizes: tuple[int, ...] = option(
        (1500, 3000, 6000, 12000),
        "labelled grasps per dataset (before the 180 deg copies), comma-separated, increasing, each a multiple "
        f"of {STEP} (one scene per known object); the paper's is 1500",
        metavar="N[,N...]",
        parse=parse_sizes,
    )
    world: str = option("paper", "the simulated world (sim/worlds.py: text, paper, harsh)", metavar="NAME")
    seed: int = option(0, "master seed of the dataset, the trainings and Table I, >= 0", metavar="S")
    table1_attempts: int = option(
        0, "Table I attempts per object and learned policy at each size (0: Table I skipped)", metavar="N"
    )
    bank_scenes: int = option(60, "scenes per set of the banks simulated when none are given", metavar="N")
    bank_seed: int = option(0, "seed of the simulated banks (the ceiling's seed domain), >= 0", metavar="S")
    workers: int = option(2, "dataset worker processes", metavar="W")

    def __post_init__(self) -> None:
        from bayesgrasp.sim.worlds import check_world_name

        check_world_name(self.world)
        if not self.sizes:
            raise InputError("--sizes needs at least one size")
        for n in self.sizes:
            check_count("sizes", n, STEP, 1_000_000, "each grasp is a simulated trial (about 0.25 s on 2 cores)")
            if n % STEP:
                raise InputError(
                    f"sizes: {n} is not a multiple of {STEP} (one {GRASPS_PER_SCENE}-grasp scene per object)"
                )
        if list(self.sizes) != sorted(set(self.sizes)):
            raise InputError(f"sizes must increase without repeats, got {','.join(map(str, self.sizes))}")
        check_count("seed", self.seed, 0, 2**63 - 1)
        check_count("table1_attempts", self.table1_attempts, 0, 1000, "each is one simulated attempt per policy")
        check_count("bank_scenes", self.bank_scenes, 1, 10_000, "each scene simulates 54 trials")
        check_count("bank_seed", self.bank_seed, 0, 2**63 - 1)
        check_count("workers", self.workers, 1, 256)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def datagen_config(cfg: ScalingConfig):
    """The largest dataset's ``DatagenConfig`` (the smaller ones are its first scenes)."""
    from bayesgrasp.datagen.config import DatagenConfig
    from bayesgrasp.sim.objects.registry import object_names

    return DatagenConfig.in_world(
        cfg.world,
        objects=tuple(object_names("known")),
        grasps_per_object=max(cfg.sizes) // N_KNOWN,
        grasps_per_scene=GRASPS_PER_SCENE,
        seed=cfg.seed,
    )


def train_config(cfg: ScalingConfig, kind: str):
    """The quick preset's training config (its seed), RGB windows for the GRE as ``reproduce``'s."""
    from bayesgrasp.benchmarks.reproduce import preset

    tc = preset("quick").train_config(cfg.seed)
    if kind == "gre" and tc.depth_channel:
        tc = dataclasses.replace(tc, depth_channel=False)
    return tc


def _sha(path: Path) -> str:
    from bayesgrasp.core.provenance import file_sha256

    return file_sha256(path)[:16]


def held_top(rows: list[dict], pick: str) -> dict:
    """Of the bank's windows where any candidate held the target (slippery or stable), how many
    whose ``pick`` held it: issue 22's "the top candidate holds the target" figure."""
    any_held = [r for r in rows if sum(r["candidate_outcomes"][o] for o in HELD) > 0]
    k = sum(1 for r in any_held if r["outcomes"][pick] in HELD)
    return {"held": k, "windows_any_held": len(any_held), "rate": k / len(any_held) if any_held else float("nan")}


def bank_figures(doc: dict) -> dict:
    """The figures of one ranked bank (``score_bank``'s document) kept per size and set."""
    s = doc["summary"]
    out = {m: s[m]["rate"] for m in (*TOP, "best", "random")}
    out["n_scenes"] = s["best"]["n"]
    out["held_top"] = {m: held_top(doc["rows"], m) for m in TOP}
    out["scg_vs_vision_p"] = s["scg_vs_vision"]["p_value"]
    auc = s["in_window_auc"]
    out["in_window_auc"] = {"vision_held": auc["vision_held"]["pooled"], "scg_stable": auc["scg_stable"]["pooled"]}
    return out


def table1_figures(result) -> dict:
    """Per set: each learned policy's success over its scored attempts (all objects pooled: the
    counts of ``table1.summary_rows``' per-set rows), and the paired test of Bayesian Grasp
    against the vision baseline."""
    from bayesgrasp.benchmarks.table1 import LEARNED_POLICIES, summary_rows

    pooled = {(r["set"], r["policy"]): r for r in summary_rows(result) if r["object"] == "average"}
    out = {}
    for set_name in result.objects:
        rates = {}
        for pol in LEARNED_POLICIES:
            k, n = pooled[set_name, pol]["successes"], pooled[set_name, pol]["attempts"]
            rates[pol] = {"successes": k, "n": n, "rate": k / n if n else float("nan")}
        t = result.paired(set_name, "bayesian", "vision_based")
        out[set_name] = {
            "rates": rates,
            "paired": {
                "n_pairs": t.n_pairs,
                "only_bayesian": t.only_policy,
                "only_vision": t.only_against,
                "p_value": t.p_value,
                "headroom": t.headroom,
            },
        }
    return out


def train_size(cfg: ScalingConfig, data, n: int, folder: Path, log=print) -> dict:
    """Train the GRE, SCG and vision networks on the first ``n`` grasps' scenes of ``data`` into
    ``folder/models/<kind>/`` (read back when the size, dataset and training configs are
    unchanged). Returns the marker ``trained.json``: its ``inputs`` and, under ``test``, per network
    its training and test sizes, test accuracy and AUC."""
    from bayesgrasp.core.outputs import atomic_write_text, strict_json
    from bayesgrasp.learning import training

    inputs = json.loads(
        json.dumps(
            {
                "size": n,
                "dataset": datagen_config(cfg).to_dict(),
                "train": {k: dataclasses.asdict(train_config(cfg, k)) for k in NETWORKS},
            }
        )
    )
    marker = folder / "models" / "trained.json"
    if marker.is_file() and (doc := json.loads(marker.read_text())).get("inputs") == inputs:
        log(f"data_scaling: {n} grasps: networks read back from {marker.parent}")
        return doc
    sub = data.first_scenes(n // GRASPS_PER_SCENE)
    t0 = time.perf_counter()
    test = {}
    for kind in NETWORKS:
        r = training.train(sub, kind, train_config(cfg, kind), folder / "models" / kind, progress=False)
        test[kind] = {
            "n_train": r.n_train,
            "n_test": r.n_test,
            "accuracy": r.test_accuracy,
            "auc": r.test_figures.get("auc"),
        }
        log(f"data_scaling: {n} grasps: {kind} trained on {r.n_train} patches, test AUC {test[kind]['auc']}")
    test["seconds"] = time.perf_counter() - t0
    test["valid_grasps"], test["scenes"] = sub.n_grasps, sub.n_scenes
    atomic_write_text(marker, strict_json({"inputs": inputs, "test": test}))
    return json.loads(marker.read_text())


def run_size(cfg: ScalingConfig, data, n: int, banks: dict[str, tuple[dict, str]], folder: Path, log=print) -> dict:
    """The row of size ``n``: its networks (``train_size``), the banks (``{set: (bank, its file's
    hash)}``, loaded once for every size) ranked with them, Table I if asked (read back when every
    input is unchanged)."""
    from bayesgrasp.benchmarks import candidate_ceiling as cc
    from bayesgrasp.benchmarks.policies import load_networks
    from bayesgrasp.core.outputs import atomic_write_text, strict_json

    trained = train_size(cfg, data, n, folder, log)
    test = trained["test"]
    inputs = json.loads(
        json.dumps(
            {
                "size": n,
                "trained": trained["inputs"],
                "banks": {s: sha for s, (_, sha) in banks.items()},
                "table1_attempts": cfg.table1_attempts,
                "world": cfg.world,
            }
        )
    )
    row_file = folder / "row.json"
    if row_file.is_file() and (row := json.loads(row_file.read_text())).get("inputs") == inputs:
        log(f"data_scaling: {n} grasps: row read back from {row_file}")
        return row
    models = folder / "models"
    nets = load_networks(models, ("scg", "vision"))
    ranked = {}
    for set_name, (bank, _) in banks.items():
        doc = cc.score_bank(bank, nets["scg"], nets["vision"], models)
        atomic_write_text(folder / f"bank_{set_name}.json", json.dumps(doc, indent=1))
        ranked[set_name] = bank_figures(doc)
    t1, t1_s = None, 0.0
    if cfg.table1_attempts:
        from bayesgrasp.benchmarks.policies import LearnedSource
        from bayesgrasp.benchmarks.table1 import (
            LEARNED_POLICIES,
            Table1Config,
            default_processes,
            run_table1,
            write_outputs,
        )

        t = time.perf_counter()
        t1_cfg = Table1Config(
            attempts_per_object=cfg.table1_attempts, policies=LEARNED_POLICIES, seed=cfg.seed, world=cfg.world
        )
        log(f"data_scaling: {n} grasps: Table I ({cfg.table1_attempts} attempts per object and policy)")
        source = LearnedSource(models, "random")  # the two sets side by side, the same attempts as in one process
        result = run_table1(t1_cfg, source, [], progress=False, processes=default_processes())
        (folder / "table1").mkdir(exist_ok=True)
        write_outputs(result, folder / "table1", extra={"models": str(models), "select": "random", "novel_mesh": None})
        t1, t1_s = table1_figures(result), time.perf_counter() - t
    row = {
        "inputs": inputs,
        "grasps": n,
        "valid_grasps": test["valid_grasps"],
        "scenes": test["scenes"],
        "test": {k: test[k] for k in NETWORKS},
        "bank": ranked,
        "table1": t1,
        "seconds": {"training": test["seconds"], "table1": t1_s},
    }
    atomic_write_text(row_file, strict_json(row))
    return json.loads(row_file.read_text())


def make_banks(cfg: ScalingConfig, models: Path, folder: Path, log=print, progress: bool = True) -> dict[str, Path]:
    """Simulate one bank per set with the networks in ``models`` (kept; reused when its config is the same)."""
    from bayesgrasp.benchmarks import candidate_ceiling as cc

    out = {}
    folder.mkdir(parents=True, exist_ok=True)
    for set_name in SETS:
        path = folder / f"{set_name}.npz"
        ccfg = cc.CeilingConfig(scenes=cfg.bank_scenes, set_name=set_name, seed=cfg.bank_seed, world=cfg.world)
        if path.is_file() and json.loads(str(cc.load_bank(path)["config"])) == dataclasses.asdict(ccfg):
            log(f"data_scaling: {set_name} bank read back from {path}")
        else:
            log(f"data_scaling: simulating the {set_name} bank ({cfg.bank_scenes} scenes, 54 candidates each)")
            cc.save_bank(cc.simulate_bank(ccfg, models, progress=progress), path)
        out[set_name] = path
    return out


def markdown(doc: dict) -> str:
    from bayesgrasp.core.formatting import num, pct

    cfg, rows = doc["config"], doc["rows"]
    lines = [
        f"# How much tactile experience the prior needs (world `{cfg['world']}`, seed {cfg['seed']})",
        "",
        "Nested datasets (each the first scenes of the largest), the three networks trained as the quick preset "
        "trains them. In-window top-1: the share of the bank's windows whose top candidate succeeded (score > "
        "0.85 on the target); *best*: any of the 54 (the ceiling); *held*: the top candidate held the target, of "
        "the windows where any candidate did. Test AUC on each size's own test split.",
        "",
        "| grasps | set | SCG top-1 | vision top-1 | product top-1 | best | SCG held | vision held | "
        "SCG AUC (in window / test) | vision AUC (in window / test) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        for s, b in r["bank"].items():
            lines.append(
                f"| {r['grasps']} | {s} ({b['n_scenes']}) | {pct(b['scg_top'])} % | {pct(b['vision_top'])} % | "
                f"{pct(b['product_top'])} % | {pct(b['best'])} % | {pct(b['held_top']['scg_top']['rate'])} % | "
                f"{pct(b['held_top']['vision_top']['rate'])} % | {num(b['in_window_auc']['scg_stable'])} / "
                f"{num(r['test']['scg']['auc'])} | {num(b['in_window_auc']['vision_held'])} / "
                f"{num(r['test']['vision']['auc'])} |"
            )
    if any(r["table1"] for r in rows):
        lines += [
            "",
            f"Table I ({cfg['table1_attempts']} attempts per object and policy, the learned policies with each "
            "size's networks; McNemar exact p of bayesian against vision_based on the paired scenes):",
            "",
            "| grasps | set | vision_based | bayesian | bayesian_best | only bayesian / only vision | p |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            for s, t in (r["table1"] or {}).items():
                rt, pt = t["rates"], t["paired"]
                lines.append(
                    f"| {r['grasps']} | {s} | {pct(rt['vision_based']['rate'])} % | {pct(rt['bayesian']['rate'])} % | "
                    f"{pct(rt['bayesian_best']['rate'])} % | {pt['only_bayesian']} / {pt['only_vision']} | "
                    f"{pt['p_value']:.3g} |"
                )
    return "\n".join(lines) + "\n"


def plot(doc: dict, path: Path) -> None:
    """Top-1 (and Table I success) against the number of labelled grasps, log-2 axis; solid
    known, dashed novel."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = doc["rows"]
    with_t1 = any(r["table1"] for r in rows)
    fig = Figure(figsize=(10.5 if with_t1 else 5.6, 4.2))
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, 2 if with_t1 else 1, i + 1) for i in range(2 if with_t1 else 1)]
    x = [r["grasps"] for r in rows]
    for ls, s in zip(("-", "--"), SETS):
        if not all(s in r["bank"] for r in rows):
            continue
        for c, m in enumerate((*TOP, "best")):
            axes[0].plot(
                x,
                [100 * r["bank"][s][m] for r in rows],
                ls=ls,
                marker="o",
                color=f"C{c}" if m != "best" else "0.4",
                label=f"{m.replace('_top', '')}, {s}",
            )
        if with_t1:
            for c, pol in enumerate(("vision_based", "bayesian", "bayesian_best")):
                axes[1].plot(
                    x,
                    [100 * r["table1"][s]["rates"][pol]["rate"] for r in rows],
                    ls=ls,
                    marker="o",
                    color=f"C{(1, 0, 2)[c]}",
                    label=f"{pol}, {s}",
                )
    axes[0].set_title("in-window top-1 (candidate banks)")
    if with_t1:
        axes[1].set_title(f"Table I success ({doc['config']['table1_attempts']} attempts per object)")
    for ax in axes:
        ax.set_xscale("log", base=2)
        ax.set_xticks(x, [str(v) for v in x])
        ax.set_xlabel("labelled grasps (before the 180 deg copies)")
        ax.set_ylabel("success [%]")
        ax.set_ylim(0, 100)
        ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def run(cfg: ScalingConfig, out: Path, banks: dict[str, Path] | None = None, progress: bool = True, log=print) -> dict:
    """The whole benchmark into ``out``; its document (also written as ``data_scaling.json``)."""
    from bayesgrasp.benchmarks import candidate_ceiling as cc
    from bayesgrasp.core.outputs import atomic_write_text
    from bayesgrasp.core.provenance import float_path, package_versions
    from bayesgrasp.datagen.config import RunOptions
    from bayesgrasp.datagen.factory import generate
    from bayesgrasp.learning.vpt import load_vpt

    dcfg = datagen_config(cfg)
    (out / "dataset").mkdir(parents=True, exist_ok=True)
    vpt = out / "dataset" / "vpt.h5"
    t0 = time.perf_counter()
    s = generate(dcfg, vpt, RunOptions(workers=cfg.workers, progress=progress), resume=True)
    data_s = time.perf_counter() - t0
    log(f"data_scaling: dataset {vpt}: {s.n_grasps} grasps ({s.n_invalid} invalid)")
    data = load_vpt(vpt, with_depth=train_config(cfg, "scg").depth_channel)
    sizes = list(cfg.sizes)
    if banks is None:  # simulated with the smallest size's networks (their GRE chooses the windows)
        train_size(cfg, data, sizes[0], out / f"n{sizes[0]}", log)
        banks = make_banks(cfg, out / f"n{sizes[0]}" / "models", out / "banks", log, progress)
    hashes = {set_name: _sha(path) for set_name, path in banks.items()}  # once, not per size
    loaded = {set_name: (cc.load_bank(path), hashes[set_name]) for set_name, path in banks.items()}
    rows = [run_size(cfg, data, n, loaded, out / f"n{n}", log) for n in sizes]
    doc = {
        "benchmark": "data_scaling",
        "config": cfg.to_dict(),
        "dataset": {"path": str(vpt), "config": dcfg.to_dict(), "seconds": data_s},
        "banks": {k: {"path": str(p), "sha256_16": hashes[k]} for k, p in banks.items()},
        "rows": rows,
        "package_versions": package_versions(),
        "float_path": float_path(),
    }
    plot(doc, out / "data_scaling.png")
    atomic_write_text(out / "data_scaling.json", json.dumps(doc, indent=1, default=str) + "\n")
    atomic_write_text(out / "data_scaling.md", markdown(doc) + "\n![data scaling](data_scaling.png)\n")
    return doc


def main(argv: list[str] | None = None) -> int:
    opts = ConfigOptions(ScalingConfig)
    p = Parser(prog=PROG, description=__doc__, formatter_class=HelpFormatter)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created; a run in it resumes)")
    p.add_argument("--bank-known", metavar="FILE.npz", help="a candidate_ceiling bank of the known set to rank")
    p.add_argument("--bank-novel", metavar="FILE.npz", help="a candidate_ceiling bank of the novel set to rank")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    opts.add_to(p, title="benchmark (ScalingConfig)")
    a = p.parse_args(argv)

    def body() -> int:
        import bayesgrasp.learning  # noqa: F401 - every size trains: without the learn extra, say so first
        from bayesgrasp.benchmarks import candidate_ceiling as cc
        from bayesgrasp.core.outputs import OutputFolders, check_dir

        cfg = opts.build(a)
        given = {"known": a.bank_known, "novel": a.bank_novel}
        banks = None
        if any(given.values()):
            if not all(given.values()):
                raise InputError("give both --bank-known and --bank-novel, or neither (the banks are then simulated)")
            banks = {}
            for s, f in given.items():
                bank = cc.load_bank(Path(f))  # refused here, before any work, when it is not a bank
                made = json.loads(str(bank["config"]))
                if made.get("set_name") != s or made.get("world") != cfg.world:
                    raise InputError(
                        f"--bank-{s} {f}: a bank of set {made.get('set_name')!r} in world {made.get('world')!r}; "
                        f"this run needs set {s!r} in world {cfg.world!r}"
                    )
                banks[s] = Path(f)
        with OutputFolders() as folders:
            out = check_dir(Path(a.out), "--out", folders)
            doc = run(cfg, out, banks, progress=not a.no_progress)
        print(markdown(doc))
        print(f"wrote {out / 'data_scaling.md'}")
        return 0

    return run_guarded(PROG, body)


if __name__ == "__main__":
    sys.exit(main())
