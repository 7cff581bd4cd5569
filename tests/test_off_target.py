"""Simulate only what Table I's label needs: a trial that closes on a neighbour of its target stops
at the close (``Cell.run_trials(targets=...)``), its attempt a neighbour lifted as the full trial's
is; a trial on its target, or of a policy that picks by the simulated score, runs as before."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bayesgrasp.benchmarks.attempt_outcomes import outcome
from bayesgrasp.benchmarks.table1 import HeuristicPolicy, LearnedPolicy, Policy, Table1Config, heuristic_grasp
from bayesgrasp.benchmarks.table1.policies import SceneView
from bayesgrasp.benchmarks.table1.runner import scene_attempts
from bayesgrasp.sim import Cell, Grasp
from bayesgrasp.sim.objects.registry import get_object
from bayesgrasp.sim.worlds import get_world

OBJECTS = ("flashlight", "metal_bar")


@pytest.fixture(scope="module")
def two():
    cfg = get_world("paper").cell
    cell = Cell([get_object(n) for n in OBJECTS], cfg)
    cx, cy = cfg.scene.workspace_center_xy_m
    scene = cell.new_scene(0, np.array([[cx, cy - 0.08, 0.0], [cx, cy + 0.08, 0.0]]))
    grasps = [Grasp(*heuristic_grasp(scene.object_mask, k)) for k in range(len(OBJECTS))]
    return cell, scene, grasps


def test_a_trial_that_closes_on_a_neighbour_stops_at_the_close(two):
    cell, scene, grasps = two
    # both centred grasps, each once with the other object as the target and once without targets
    full = cell.run_trials([scene] * 2, grasps, [3, 4], nthread=1)
    on_neighbour = cell.run_trials([scene] * 2, grasps, [3, 4], nthread=1, targets=[1, 0])
    on_target = cell.run_trials([scene] * 2, grasps, [3, 4], nthread=1, targets=[0, 1])
    for k, name in enumerate(OBJECTS):
        assert full[k].truth.grasped_object == name and full[k].truth.lifted  # both hold their object
        stopped = on_neighbour[k]
        assert stopped.off_target == name and stopped.valid
        assert stopped.truth.grasped_object == name  # read at the close, as the full trial's
        assert stopped.n_steps < full[k].n_steps / 3
        assert "off_target" in stopped.to_dict() and "off_target" not in full[k].to_dict()
        same = on_target[k]
        assert same.off_target == "" and same.n_steps == full[k].n_steps
        np.testing.assert_array_equal(same.tactile_counts, full[k].tactile_counts)
        assert same.truth.to_dict() == full[k].truth.to_dict()
    with pytest.raises(ValueError, match="targets"):
        cell.run_trials([scene], grasps[:1], [3], targets=[0, 1])


class _ByScore(Policy):
    """A policy that chooses after the simulation (as the oracle does), proposing ``grasp``."""

    name = "oracle"
    picks_after_simulation = True

    def __init__(self, grasp):
        self.grasp = grasp

    def candidates(self, view):
        return [self.grasp]


def test_table1_counts_a_neighbour_stopped_at_the_close_as_the_full_trial_would(two):
    from bayesgrasp.core.metric import score_tactile

    cell, scene, grasps = two
    g_neighbour = (grasps[1].u_px, grasps[1].v_px, grasps[1].angle_deg)
    learned = LearnedPolicy("vision_based", lambda rgb, rng, allowed, depth: g_neighbour)
    config = Table1Config(attempts_per_object=1, oracle_samples=2, seed=0, world="paper")
    view = SceneView(scene.rgb, scene.depth, scene.object_mask, 0, None, 11)
    full = cell.run_trials([scene], [Grasp(*g_neighbour)], [5], nthread=1)[0]
    assert full.truth.grasped_object == "metal_bar" and full.valid and full.off_target == ""
    full_score = float(score_tactile(full.tactile_counts[None]).score[0])

    a = scene_attempts(cell, scene, 5, view, [learned, HeuristicPolicy()], config, "known", 0, OBJECTS, 1)[0]
    assert a.object_name == "flashlight" and a.grasped_object == "metal_bar" and a.valid and not a.success
    assert outcome(a) == "neighbour" and math.isnan(a.score) and "stopped at the close" in a.note
    # a policy that picks by the simulated score needs the whole trial, so the shared one runs whole
    both = scene_attempts(cell, scene, 5, view, [learned, _ByScore(g_neighbour)], config, "known", 0, OBJECTS, 1)
    assert [b.score for b in both] == [full_score, full_score]
    assert outcome(both[0]) == "neighbour" and "stopped" not in both[0].note
