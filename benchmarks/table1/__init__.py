"""Table I of the paper in simulation: grasp success per object and policy (issue 7).

The package by what it holds (issue 26): ``config`` (the policies, sets and ``Table1Config``),
``result`` (``Attempt``, ``Table1Result``), ``policies`` (each policy an object, the reference
grasps, attribution), ``scheduling`` (objects, cells, seeds, ``TargetSchedule``), ``runner``
(``run_table1``) and ``report`` (rows, Markdown, chart, ``write_outputs``); the statistics are
``bayesgrasp.core.stats``. Every name is importable from here, as before.

Protocol (paper Sec. V.D, with what it leaves open made explicit):

* The five objects of a set lie at random, non-overlapping poses in the 400 x 300 mm
  workspace for every scene (``Cell.new_scene`` with a seed derived from the master seed).
  Every policy sees the same scene (the same settled state and global image) and the trial
  seeds are shared, so policies differ only in the grasp they choose.
* Each policy makes one attempt per scene; the cell executes it with the full shake protocol
  and the eq. 1 score decides success (score > 0.85, as in the paper). Only what the outcome
  needs is simulated: a trial whose fingers close on a neighbour of the target (targeted runs)
  stops at the close (``Cell.run_trials(targets=...)``): the attempt failed whatever the shakes
  would do, its outcome is a neighbour lifted, and its score is left NaN (not simulated). A
  candidate of a policy that picks by the simulated score (the oracle) always runs whole.
* **Attribution**: an attempt belongs to the object that touched both pads when the fingers
  closed (``Truth.grasped_object``). An attempt with nothing between the fingers belongs to
  the object whose pixels are nearest the grasp point, if it is within ``miss_radius_px``
  (a failed attempt at that object); farther away it is a *miss*, counted per policy and
  reported, but not attributed to any object.
* Scenes are drawn until every policy has ``attempts_per_object`` attempts on every object
  (or ``max_scenes_per_set`` is reached, which the report says); each object's first N
  attempts in scene order are scored.
* Policies: ``vision_based`` and ``bayesian`` (the paper's two: the same two-phase policy
  with the vision-only network or the SCG), plus three references the paper lacks:
  ``random`` (a random pixel of a random object, random angle), ``heuristic`` (the centroid
  of a random object's pixels, fingers across its principal axis) and ``oracle`` (the best by
  score of ``oracle_samples`` grasps on a random object, each simulated: the heuristic grasp
  and ``oracle_samples - 1`` random ones drawn like the random policy's (the first is its
  grasp; identical grasps are simulated once), so the ceiling is never below the heuristic on the
  same scene).
  The reference policies pick their object uniformly so every object gets attempts.
* No per-object tuning: one config for all objects.

Outputs (``run_table1`` -> ``write_outputs``): ``table1.csv`` (one row per set, object and
policy: attempts, successes, rate, Wilson 95 % interval), ``table1.md`` (our rates beside the
paper's, relative improvement of Bayesian Grasp over the vision baseline), ``table1.png``
(bar chart with intervals), ``table1_config.json`` (config, seeds, package versions) and
``table1_attempts.csv`` (every attempt).
"""

from bayesgrasp.benchmarks.table1.config import (
    ALL_POLICIES,
    BETTER_POLICIES,
    LEARNED_POLICIES,
    MAX_ATTEMPTS,
    PAIRED,
    PAPER_POLICIES,
    REFERENCE_POLICIES,
    S_PER_ATTEMPT,
    SETS,
    SUCCESS_SCORE,
    Table1Config,
)
from bayesgrasp.benchmarks.table1.policies import (
    HeuristicPolicy,
    LearnedPolicy,
    OraclePolicy,
    Policy,
    PolicyFn,
    RandomPolicy,
    SceneView,
    attribute,
    heuristic_grasp,
    make_policies,
    object_pixels,
    random_grasp,
)
from bayesgrasp.benchmarks.table1.report import bar_chart, markdown_table, summary_rows, write_outputs
from bayesgrasp.benchmarks.table1.result import Attempt, Table1Result
from bayesgrasp.benchmarks.table1.runner import default_processes, run_table1, scene_attempts
from bayesgrasp.benchmarks.table1.scheduling import (
    TargetSchedule,
    cell_config,
    scene_placement_seeds,
    scene_seeds,
    set_objects,
    set_seed_sequences,
)
from bayesgrasp.core.stats import ALPHA, PairedTest, mcnemar_exact, wilson_interval

__all__ = [
    "ALL_POLICIES",
    "ALPHA",
    "BETTER_POLICIES",
    "LEARNED_POLICIES",
    "MAX_ATTEMPTS",
    "PAIRED",
    "PAPER_POLICIES",
    "REFERENCE_POLICIES",
    "SETS",
    "SUCCESS_SCORE",
    "S_PER_ATTEMPT",
    "Attempt",
    "HeuristicPolicy",
    "LearnedPolicy",
    "OraclePolicy",
    "PairedTest",
    "Policy",
    "PolicyFn",
    "RandomPolicy",
    "SceneView",
    "Table1Config",
    "Table1Result",
    "TargetSchedule",
    "attribute",
    "bar_chart",
    "cell_config",
    "heuristic_grasp",
    "make_policies",
    "markdown_table",
    "mcnemar_exact",
    "object_pixels",
    "random_grasp",
    "default_processes",
    "run_table1",
    "scene_attempts",
    "scene_placement_seeds",
    "scene_seeds",
    "set_objects",
    "set_seed_sequences",
    "summary_rows",
    "wilson_interval",
    "write_outputs",
]
