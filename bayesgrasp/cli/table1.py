"""``bayesgrasp table1``: the paper's Table I rerun in simulation (benchmarks/table1/)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from bayesgrasp.core.errors import InputError

DESCRIPTION = """\
Rerun Table I of the paper in simulation. For every scene the five objects of a set lie at
random in the 400 x 300 mm workspace; each policy looks at the same global image, chooses a
grasp, and the cell executes it with the shake protocol; success is an eq. 1 score > 0.85.
An attempt counts for the object between the fingers at closing (else for the object nearest
the grasp point within --miss-radius-px, as a failure; else it is a reported miss). Scenes
are drawn until every policy has N attempts on every object.

Policies: vision_based and bayesian (the paper's two-phase policy with the vision-only
network or the SCG; they need trained networks: --models DIR with gre/, scg/ and vision/
subfolders holding model.pt, as `bayesgrasp reproduce` writes them), and the references
random (random object pixel and angle), heuristic (centroid, fingers across the principal
axis) and oracle (best of --oracle-samples simulated grasps)."""

EPILOG = """\
outputs in --out DIR:
  table1.md            our success rates with 95 % Wilson intervals beside the paper's
  table1.csv           set, object, policy, attempts, successes, rate, wilson_low/high, paper_rate
  table1.png           bar chart with intervals (paper values as black ticks)
  table1_attempts.csv  every attempt (scene, policy, object, grasp, score, success)
  table1_config.json   config, seeds, objects, package versions

--novel-mesh DIR adds every mesh in DIR to the novel set; DIR/manifest.json gives each
file's mass and scale: {"mug.stl": {"mass_g": 250, "scale": 0.001}, ...}.

exit status: 0 done; 2 bad input (unknown set or policy, N < 1, missing checkpoints,
bad manifest, unwritable --out).

examples:
  bayesgrasp table1 --models results/quick/models --attempts 50 --out results/table1
  bayesgrasp table1 --policies random,heuristic,oracle --attempts 5 --sets known --out /tmp/t1"""


def _options():
    from bayesgrasp.benchmarks.table1 import Table1Config
    from bayesgrasp.core.options import ConfigOptions

    return ConfigOptions(Table1Config)


def configure(p: argparse.ArgumentParser) -> None:
    """Add the ``table1`` options: Table1Config's fields, the policies' networks, the output."""
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created; files in it are replaced)")
    _options().add_to(p, title="benchmark (benchmarks.table1.Table1Config)")
    g = p.add_argument_group("policies and objects")
    g.add_argument("--models", metavar="DIR", help="folder with gre/, scg/, vision/ checkpoints (model.pt)")
    g.add_argument(
        "--select",
        default="random",
        choices=("random", "most_confident", "best_of_top_windows"),  # bayesgrasp.policy.SELECT_MODES (no torch here)
        help="GRE window choice among positives of the learned policies (paper: random)",
    )
    g.add_argument("--novel-mesh", metavar="DIR", help="add the meshes of DIR (with manifest.json) to the novel set")
    p.add_argument(
        "--processes",
        type=int,
        default=None,
        metavar="P",
        help="run the object sets side by side in P processes (at most one per set; the same attempts as "
        "in one process); default: 2 on a machine with 2 or more CPUs, else 1",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def interrupted(args: argparse.Namespace) -> str:
    return f"nothing was written to {args.out} (a Table I run does not resume); run the command again"


def load_novel_meshes(folder: str | Path) -> list:
    """ObjectModels for every mesh listed in ``folder/manifest.json``."""
    from bayesgrasp.sim.objects.user_mesh import load_user_mesh

    folder = Path(folder)
    manifest = folder / "manifest.json"
    if not manifest.is_file():
        raise InputError(f"--novel-mesh {folder}: no manifest.json there (a map of file name -> {{mass_g, scale}})")
    try:
        entries = json.loads(manifest.read_text())
    except json.JSONDecodeError as exc:
        raise InputError(f"{manifest}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(entries, dict) or not entries:
        raise InputError(f"{manifest}: must be a non-empty object mapping file names to {{mass_g, scale}}")
    objs = []
    for name, e in sorted(entries.items()):
        if not isinstance(e, dict) or "mass_g" not in e:
            raise InputError(f"{manifest}: entry {name!r} needs a mass_g")
        objs.append(load_user_mesh(folder / name, e["mass_g"], scale=e.get("scale", 1.0)))
    return objs


def _with_models_world(cfg, args: argparse.Namespace):
    """A run with trained networks is simulated in the world they were trained in unless
    ``--world`` says otherwise; the line on stderr says which (``learning.checkpoints``)."""
    if not args.models:
        return cfg
    from bayesgrasp.learning.checkpoints import in_models_world

    return in_models_world(cfg, args.models, _options().given(args).get("world"), "table1")


def run(args: argparse.Namespace) -> int:
    from bayesgrasp.benchmarks.policies import LearnedSource
    from bayesgrasp.benchmarks.table1 import default_processes, markdown_table, run_table1, write_outputs
    from bayesgrasp.core.errors import check_count
    from bayesgrasp.core.outputs import check_dir, staged_dir

    cfg = _options().build(args)
    processes = default_processes() if args.processes is None else args.processes
    check_count("--processes", processes, 1, 64, "at most one process per object set is used")
    if args.select == "best_of_top_windows" and cfg.candidate_rule == "authors":
        raise InputError(
            "--select best_of_top_windows ranks 162 candidates at once; the authors' candidate rule searches one "
            "window at a time: add --candidate-rule most_probable"
        )
    out = check_dir(args.out)
    learned = LearnedSource(args.models, args.select)  # loaded where each set runs
    learned.check(cfg.policies)  # the checkpoints, before anything else
    cfg = _with_models_world(cfg, args)
    extra = load_novel_meshes(args.novel_mesh) if args.novel_mesh else []
    result = run_table1(cfg, learned, extra, progress=not args.no_progress, processes=processes)
    with staged_dir(out) as tmp:
        paths = write_outputs(
            result, tmp, extra={"models": args.models, "select": args.select, "novel_mesh": args.novel_mesh}
        )
    print(markdown_table(result))
    print("written: " + ", ".join(str(out / p.name) for p in paths.values()))
    return 0
