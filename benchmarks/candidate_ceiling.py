"""Does the tactile knowledge reach the decision? Every candidate of the chosen window, simulated.

A cheap, paired measure to choose among variants before spending Table I runs (issue 12). For
each scene (its own seed domain, ``core.seeds.CANDIDATE_CEILING``, disjoint from the datasets
and from Table I), the target object is taken in turn; the GRE of the Bayesian Grasp policy
picks its window among those that show the target (``select`` as the policy's, "random" by
default, the paper), and all 54 candidates of that window (3 x 3 positions x 6 angles) are
simulated with the shake protocol on the same settled scene and trial seed. A candidate succeeds
when its trial is valid, its eq. 1 score is > 0.85 and it lifted the target. Reported, over the
scenes, with 95 % Wilson intervals:

- ``scg_top``: the SCG's most probable candidate (what Bayesian Grasp executes);
- ``vision_top``: the vision network's most probable candidate of the same window;
- ``product_top``: the candidate with the largest P_SCG(stable) x P_vision(not falling), the two
  networks combined (a variant of the configuration choice);
- ``random``: one candidate drawn uniformly (seeded);
- ``best``: any candidate succeeds: the in-window ceiling the policy structure allows;

and McNemar's exact test of ``scg_top`` against ``vision_top`` on the paired windows.

What each pick did (``outcomes``): ``invalid``, ``other`` (closed on another object), or the
eq. 1 class of a grasp on the target (``failure`` also when the fingers closed on nothing).
Tactile knowledge can only help where a grasp holds the target without being stable:
``headroom`` is the share of windows whose vision-top candidate held the target but slipped or
fell, the most a stability label could add over the vision baseline at equal skill otherwise;
``candidate_outcomes`` counts the classes of every simulated candidate, to show how often a
window offers a held but unstable grasp at all.

    python -m bayesgrasp.benchmarks.candidate_ceiling --models results/quick/models --scenes 20 \
        [--set known] [--seed 0] [--out results/candidate_ceiling]

Writes ``candidate_ceiling.json`` (config, per-scene rows, summary) and ``bank.npz`` (the scenes,
windows and every candidate's outcome) and prints the table. Simulating is the cost (3.5-6 s a
scene on 2 cores); ``--bank OUT/bank.npz --models OTHER`` ranks the same simulated candidates
with other SCG / vision networks in seconds, which is how variants are compared (the windows stay
those of the bank's GRE):

    python -m bayesgrasp.benchmarks.candidate_ceiling --models results/variant/models \
        --bank results/candidate_ceiling/bank.npz --out results/candidate_ceiling_variant
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from bayesgrasp.benchmarks.policies import load_networks
from bayesgrasp.core.errors import InputError, UnknownNameError, check_count
from bayesgrasp.core.options import ConfigOptions, Parser, option, run_guarded

MEASURES = ("scg_top", "vision_top", "product_top", "random", "best")
PICKS = ("scg_top", "vision_top", "product_top", "random")
OUTCOMES = ("invalid", "other", "failure", "falling", "slippery", "stable")


def outcome(valid: bool, score: float, grasped: str, target: str) -> str:
    """What one candidate did (``OUTCOMES``): ``invalid``; ``failure`` when the fingers closed on
    nothing; ``other`` when they closed on another object; else the eq. 1 class of the grasp."""
    from bayesgrasp.core.constants import CLASS_NAMES
    from bayesgrasp.core.metric import classify

    if not valid:
        return "invalid"
    if not grasped:  # nothing between both pads once closed
        return "failure"
    if grasped != target:
        return "other"
    return CLASS_NAMES[int(classify(score))]


@dataclasses.dataclass(frozen=True)
class CeilingConfig:
    """What one run does; saved with its output."""

    scenes: int = option(20, "scenes (one window each, 54 simulated candidates per scene)", metavar="N")
    set_name: str = option("known", "object set", flag="--set", choices=("known", "novel"))
    select: str = option("random", "the GRE window choice among the target's positive windows", metavar="MODE")
    seed: int = option(0, "master seed, >= 0", metavar="S")
    world: str = option(
        "text",
        "the simulated world (sim/worlds.py: text, paper, harsh); on the command line the networks' world when "
        "not given",
        metavar="NAME",
    )

    def __post_init__(self) -> None:
        from bayesgrasp.policy import SELECT_MODES
        from bayesgrasp.sim.worlds import check_world_name

        check_world_name(self.world)
        check_count("scenes", self.scenes, 1, 10_000, "each scene simulates 54 trials (about 5 s on 2 cores)")
        check_count("seed", self.seed, 0, 2**63 - 1)
        if self.select not in SELECT_MODES:
            raise UnknownNameError(f"unknown select mode {self.select!r}; valid: {', '.join(SELECT_MODES)}")


def simulate_bank(cfg: CeilingConfig, models: Path, progress: bool = True, nets: dict | None = None) -> dict:
    """Settle ``cfg.scenes`` scenes, let the Bayesian Grasp policy of ``models`` (or of the loaded
    ``nets``, {"gre": ..., "scg": ...}) choose a window for
    each scene's target and simulate all 54 of its candidates: the *bank*, a dict of arrays
    (``BANK_KEYS``) that ``score_bank`` ranks with any SCG / vision pair and ``save_bank`` writes.
    The window is the GRE's (and, for ``select`` modes that use it, the SCG's of ``models``)."""
    from tqdm.auto import tqdm

    from bayesgrasp.benchmarks.table1 import Table1Config, cell_config, scene_seeds, set_objects
    from bayesgrasp.core.errors import SimulationError
    from bayesgrasp.core.metric import score_tactile
    from bayesgrasp.core.seeds import CANDIDATE_CEILING, domain_seed_sequence
    from bayesgrasp.learning import patches as patches_mod
    from bayesgrasp.learning.windows import target_windows
    from bayesgrasp.policy import TwoPhasePolicy
    from bayesgrasp.sim import Cell, Grasp

    nets = nets or load_networks(models, ("gre", "scg"))
    bayes = TwoPhasePolicy(nets["gre"], nets["scg"], cfg.select)
    cell = Cell(set_objects(cfg.set_name)[0], cell_config(Table1Config(world=cfg.world)))  # Table I's cell
    names = cell.object_names()
    root = domain_seed_sequence(CANDIDATE_CEILING, cfg.seed)
    bank = {k: [] for k in ("rgb", "depth", "object_mask", "target", "window", "candidates", "outcome", "random_pick")}
    seqs = root.spawn(4 * cfg.scenes)  # spare placements for scenes that do not settle
    bar = tqdm(total=cfg.scenes, desc="candidate ceiling", unit="scene", disable=not progress)
    for ss in seqs:
        if len(bank["target"]) == cfg.scenes:
            break
        scene_seed, pol_seed, trial_seed = scene_seeds(ss)
        try:
            scene = cell.new_scene(scene_seed)
        except SimulationError:
            continue
        target = len(bank["target"]) % len(names)
        rng = np.random.default_rng(pol_seed)
        d = bayes(scene.rgb, rng, target_windows(scene.object_mask, target), scene.depth)
        cand = patches_mod.window_candidates(tuple(bayes.origins[d.window_index]))
        recs = cell.run_trials([scene] * len(cand), [Grasp(*c) for c in cand], [trial_seed] * len(cand), nthread=0)
        scores = score_tactile(np.stack([r.tactile_counts for r in recs])).score
        what = [outcome(r.valid, float(x), r.truth.grasped_object, names[target]) for r, x in zip(recs, scores)]
        bank["rgb"].append(scene.rgb)
        bank["depth"].append(scene.depth)
        bank["object_mask"].append(scene.object_mask)
        bank["target"].append(target)
        bank["window"].append(d.window_index)
        bank["candidates"].append(cand)
        bank["outcome"].append([OUTCOMES.index(w) for w in what])
        bank["random_pick"].append(int(rng.integers(len(cand))))
        bar.update(1)
    bar.close()
    out = {k: np.asarray(v) for k, v in bank.items()}
    out["outcome"] = out["outcome"].astype(np.int8)
    out["object_names"] = np.asarray(names)
    out["config"] = np.asarray(json.dumps(dataclasses.asdict(cfg)))
    out["bank_models"] = np.asarray(str(models))
    return out


BANK_KEYS = (
    "rgb",
    "object_mask",
    "target",
    "window",
    "candidates",
    "outcome",
    "random_pick",
    "object_names",
    "config",
    "bank_models",
)
"""Arrays of a bank: (S, 300, 400, 3) uint8 images, (S, 300, 400) masks, (S,) target index
(0-based into ``object_names``) and chosen window, (S, 54, 3) candidates (u, v, angle_deg),
(S, 54) int8 outcome index into ``OUTCOMES``, (S,) the random pick; the config (JSON) and the
folder of the networks that chose the windows."""

OPTIONAL_BANK_KEYS = ("depth",)
"""Arrays a bank may lack: ``depth`` (S, 300, 400) float32 [m], the scenes' depth images. Banks
saved before it was kept lack it; they can rank RGB networks only."""


def save_bank(bank: dict, path: Path) -> None:
    """Write ``bank`` as a compressed ``.npz`` (written whole, then renamed)."""
    from bayesgrasp.core.outputs import atomic_path

    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, **{k: bank[k] for k in BANK_KEYS + OPTIONAL_BANK_KEYS if k in bank})


def load_bank(path: Path) -> dict:
    """A bank written by ``save_bank``; refuses a file that is not one."""
    try:
        with np.load(Path(path), allow_pickle=False) as f:
            bank = {k: f[k] for k in f.files}
    except (OSError, ValueError) as exc:
        raise InputError(f"--bank {path}: not a readable candidate bank ({exc})") from None
    missing = [k for k in BANK_KEYS if k not in bank]
    if missing:
        raise InputError(f"--bank {path}: not a candidate bank (missing {', '.join(missing)})")
    return bank


def score_bank(bank: dict, scg, vision, models: Path | str) -> dict:
    """Rank every window's candidates with ``scg`` and ``vision`` (``GraspNet``s) and report the
    measures of the module docstring; no simulation. A bank simulated with other networks keeps
    its windows: only the ranking inside them changes (the window choice is the bank's)."""
    from bayesgrasp.core.stats import mcnemar_exact, wilson_interval
    from bayesgrasp.policy import POSITIVE_P, candidate_probs

    if "depth" not in bank and (scg.channels == 4 or vision.channels == 4):
        raise InputError(
            "this bank has no depth images (saved by an older version): the depth-channel networks need them"
        )
    cfg = json.loads(str(bank["config"]))
    names = [str(x) for x in bank["object_names"]]
    rows = []
    pooled: dict[str, list] = {"p_scg": [], "p_vis": [], "stable": [], "held": []}
    for k in range(len(bank["target"])):
        rgb, cand = bank["rgb"][k], bank["candidates"][k]
        what = [OUTCOMES[i] for i in bank["outcome"][k]]
        ok = np.array([w == "stable" for w in what])
        depth = bank["depth"][k] if "depth" in bank else None
        p_scg = candidate_probs(scg, rgb, depth, cand)
        p_vis = candidate_probs(vision, rgb, depth, cand)
        pooled["p_scg"].append(p_scg)
        pooled["p_vis"].append(p_vis)
        pooled["stable"].append(ok)
        pooled["held"].append(np.array([w in ("slippery", "stable") for w in what]))
        idx = {
            "scg_top": int(np.argmax(p_scg)),
            "vision_top": int(np.argmax(p_vis)),
            "product_top": int(np.argmax(p_scg * p_vis)),
            "random": int(bank["random_pick"][k]),
        }
        positive = {"scg": p_scg > POSITIVE_P, "vision": p_vis > POSITIVE_P}
        rows.append(
            {
                "scene": k,
                "target": names[int(bank["target"][k])],
                # the authors' rule (policy.CANDIDATE_RULES): a positive candidate at random; its
                # expected success in this window (None: no positive candidate, a window it passes over)
                "random_positive": {n: float(ok[m].mean()) if m.any() else None for n, m in positive.items()},
                "window": int(bank["window"][k]),
                "n_valid": int(sum(w != "invalid" for w in what)),
                "n_success": int(ok.sum()),
                **{m: bool(ok[i]) for m, i in idx.items()},
                "best": bool(ok.any()),
                "outcomes": {m: what[i] for m, i in idx.items()},
                "candidate_outcomes": {o: what.count(o) for o in OUTCOMES},
            }
        )
    summary = {}
    for m in MEASURES:
        k = sum(r[m] for r in rows)
        lo, hi = wilson_interval(k, len(rows))
        summary[m] = {
            "successes": k,
            "n": len(rows),
            "rate": k / len(rows) if rows else float("nan"),
            "wilson": [lo, hi],
        }
    b = sum(1 for r in rows if r["scg_top"] and not r["vision_top"])
    c = sum(1 for r in rows if r["vision_top"] and not r["scg_top"])
    summary["scg_vs_vision"] = {"only_scg": b, "only_vision": c, "p_value": mcnemar_exact(b, c)}
    summary["outcomes"] = {m: {o: sum(r["outcomes"][m] == o for r in rows) for o in OUTCOMES} for m in PICKS}
    summary["candidate_outcomes"] = {o: sum(r["candidate_outcomes"][o] for r in rows) for o in OUTCOMES}
    held = summary["outcomes"]["vision_top"]
    summary["headroom"] = (held["slippery"] + held["falling"]) / len(rows) if rows else float("nan")
    summary["random_positive"] = {}
    for n in ("scg", "vision"):
        vals = [r["random_positive"][n] for r in rows if r["random_positive"][n] is not None]
        summary["random_positive"][n] = {
            "rate": float(np.mean(vals)) if vals else float("nan"),
            "windows_with_positive": len(vals),
            "n": len(rows),
        }
    summary["candidate_success_rate"] = float(np.mean([r["n_success"] / 54 for r in rows])) if rows else float("nan")
    summary["in_window_auc"] = in_window_auc(pooled, models)
    from bayesgrasp.core.provenance import float_path, package_versions

    return {
        "benchmark": "candidate_ceiling",
        "config": cfg,
        "models": str(models),
        "bank_models": str(bank["bank_models"]),
        "summary": summary,
        "rows": rows,
        "package_versions": package_versions(),
        "float_path": float_path(),
    }


def in_window_auc(pooled: dict, models: Path | str) -> dict:
    """How well each network tells the candidates of the chosen windows apart (issue 22): ROC AUC
    of the vision network's P(held) for "the target held" (slippery or stable) and of the SCG's
    P(stable) for "stable", over every candidate of every window (pooled) and as the mean over the
    windows holding both kinds; beside each network's AUC on its dataset's test split (its
    training's ``results.json``), which asks the same question of the dataset's grasps."""
    from bayesgrasp.core.roc import roc_auc

    out = {}
    for key, net, p_key, label in (
        ("vision_held", "vision", "p_vis", "held"),
        ("scg_stable", "scg", "p_scg", "stable"),
    ):
        p = [np.asarray(x, dtype=float) for x in pooled[p_key]]
        y = [np.asarray(x, dtype=bool) for x in pooled[label]]
        per = [roc_auc(b, a) for a, b in zip(p, y) if 0 < b.sum() < len(b)]
        test = None
        for name in ("results.json", "config.json"):  # trainings before issue 26 kept the figures in config.json
            figures = Path(models) / net / name
            if figures.is_file() and "test" in (doc := json.loads(figures.read_text())):
                test = doc["test"].get("auc")
                break
        pooled_auc = roc_auc(np.concatenate(y), np.concatenate(p)) if y else float("nan")
        out[key] = {
            "pooled": pooled_auc if np.isfinite(pooled_auc) else None,
            "window_mean": float(np.mean(per)) if per else None,
            "windows_with_both": len(per),
            "test_split": test,
        }
    return out


def run(cfg: CeilingConfig, models: Path, progress: bool = True, bank_path: Path | None = None) -> dict:
    """Simulate a bank with the checkpoints in ``models`` (gre/, scg/, vision/ with model.pt),
    write it to ``bank_path`` if given, and score it with the same networks."""
    nets = load_networks(models, ("gre", "scg", "vision"))
    bank = simulate_bank(cfg, models, progress, nets)
    if bank_path is not None:
        save_bank(bank, bank_path)
    return score_bank(bank, nets["scg"], nets["vision"], models)


def format_lines(doc: dict) -> list[str]:
    s, c = doc["summary"], doc["config"]
    lines = [
        f"candidate ceiling: {s['scg_top']['n']} scenes of the {c['set_name']} set, select={c['select']}, "
        f"seed {c['seed']} (54 simulated candidates per chosen window; success = score > 0.85 on the target)"
    ]
    for m in MEASURES:
        lo, hi = s[m]["wilson"]
        lines.append(f"  {m:<11s} {100 * s[m]['rate']:5.1f} %  [{100 * lo:.0f}-{100 * hi:.0f}]")
    for n, rp in s.get("random_positive", {}).items():
        lines.append(
            f"  {n} random positive (the authors' rule) {100 * rp['rate']:5.1f} % expected, over the "
            f"{rp['windows_with_positive']} of {rp['n']} windows with a positive candidate (it passes over the others)"
        )
    v = s["scg_vs_vision"]
    lines.append(
        f"  SCG top vs vision top, paired: only SCG {v['only_scg']}, only vision {v['only_vision']}, "
        f"McNemar exact p = {v['p_value']:.3g}; mean candidate success {100 * s['candidate_success_rate']:.1f} %"
    )
    lines.append("  what each pick did (" + " / ".join(OUTCOMES) + "):")
    for m in PICKS:
        o = s["outcomes"][m]
        lines.append(f"    {m:<11s} " + " / ".join(str(o[k]) for k in OUTCOMES))
    co = s["candidate_outcomes"]
    lines.append("    all candidates " + " / ".join(str(co[k]) for k in OUTCOMES))
    for key, what in (("vision_held", "vision P(held), target held"), ("scg_stable", "SCG P(stable), stable")):
        a = s.get("in_window_auc", {}).get(key)
        if a:
            num = lambda x: "-" if x is None else f"{x:.2f}"  # noqa: E731
            lines.append(
                f"  ROC AUC of {what}: over the windows' candidates {num(a['pooled'])} (mean within a window "
                f"{num(a['window_mean'])}, {a['windows_with_both']} windows), on its test split {num(a['test_split'])}"
            )
    lines.append(
        f"  tactile headroom: the vision top held the target but slipped or fell in {100 * s['headroom']:.1f} % "
        "of windows (the most a stability label can add at equal skill otherwise)"
    )
    return lines


PROG = "python -m bayesgrasp.benchmarks.candidate_ceiling"


def main(argv: list[str] | None = None) -> int:
    opts = ConfigOptions(CeilingConfig)
    p = Parser(prog=PROG, description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--models", required=True, metavar="DIR", help="gre/, scg/, vision/ checkpoints (reproduce's models/)"
    )
    p.add_argument("--out", default="results/candidate_ceiling", metavar="DIR", help="output folder (created)")
    p.add_argument(
        "--bank",
        metavar="FILE.npz",
        help="rank the simulated candidates of this bank (written by an earlier run as OUT/bank.npz) with the "
        "scg/ and vision/ networks of --models instead of simulating; the bank's scenes, windows and config are kept",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    opts.add_to(p, title="benchmark (CeilingConfig)")
    a = p.parse_args(argv)

    def body() -> int:
        from bayesgrasp.core.outputs import OutputFolders, atomic_write_text, check_dir

        cfg = opts.build(a)
        if not a.bank:  # simulated where the networks learned, unless --world says otherwise (issue 21)
            from bayesgrasp.learning.checkpoints import in_models_world

            cfg = in_models_world(cfg, a.models, opts.given(a).get("world"), PROG)
        with OutputFolders() as folders:  # made before the work, removed again if it fails
            out = check_dir(Path(a.out), "--out", folders)
            if a.bank:
                nets = load_networks(Path(a.models), ("scg", "vision"))
                doc = score_bank(load_bank(Path(a.bank)), nets["scg"], nets["vision"], Path(a.models))
            else:
                doc = run(cfg, Path(a.models), progress=not a.no_progress, bank_path=out / "bank.npz")
            atomic_write_text(out / "candidate_ceiling.json", json.dumps(doc, indent=2))
        print("\n".join(format_lines(doc)))
        print(f"wrote {out / 'candidate_ceiling.json'}")
        return 0

    return run_guarded(PROG, body)


if __name__ == "__main__":
    sys.exit(main())
