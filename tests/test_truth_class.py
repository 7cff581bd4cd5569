"""Tests of the truth-class rule (bayesgrasp/core/truth_class.py): pure numpy, no simulation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bayesgrasp.core.errors import InputError
from bayesgrasp.core.metric import GraspClass
from bayesgrasp.core.truth_class import TruthClassConfig, truth_class, truth_class_of
from bayesgrasp.sim.record import Truth

NAN4 = [np.nan] * 4


def one(lifted, drop, rot, slide, config=TruthClassConfig()):
    return int(truth_class(np.array(lifted), np.array(drop), np.array(rot, float), np.array(slide, float), config))


def test_not_lifted_is_failure_whether_nothing_was_pinched_or_it_fell_in_the_lift():
    assert one(False, -1, NAN4, NAN4) == GraspClass.FAILURE
    assert one(False, 0, NAN4, NAN4) == GraspClass.FAILURE


@pytest.mark.parametrize("action", [1, 2, 3, 4])
def test_dropped_during_an_action_is_falling_with_nan_after_the_drop(action):
    rot = [1.0] * (action - 1) + [np.nan] * (5 - action)
    assert one(True, action, rot, rot) == GraspClass.FALLING


def test_held_within_both_thresholds_is_stable():
    # a centred grasp: ~1.4 mm of slide over the actions, rotation well under a degree
    assert one(True, -1, [0.0, 0.02, 0.04, 0.07], [0.7, 1.4, 2.0, 2.2]) == GraspClass.STABLE


def test_slide_beyond_threshold_is_slippery_even_if_it_slides_back():
    assert one(True, -1, [0.1] * 4, [1.0, 6.0, 2.0, 1.0]) == GraspClass.SLIPPERY


def test_rotation_beyond_threshold_is_slippery():
    assert one(True, -1, [5.0, 12.0, 12.0, 12.0], [1.0] * 4) == GraspClass.SLIPPERY


def test_thresholds_are_strict_and_configurable():
    cfg = TruthClassConfig()
    at = one(True, -1, [cfg.slip_rotation_deg] * 4, [cfg.slip_slide_mm] * 4)
    assert at == GraspClass.STABLE  # exactly at both thresholds: not beyond
    assert one(True, -1, [0.0] * 4, [cfg.slip_slide_mm + 1e-9] * 4) == GraspClass.SLIPPERY
    assert one(True, -1, [cfg.slip_rotation_deg + 1e-9] * 4, [0.0] * 4) == GraspClass.SLIPPERY
    loose = TruthClassConfig(slip_slide_mm=20.0, slip_rotation_deg=45.0)
    assert one(True, -1, [30.0] * 4, [15.0] * 4, loose) == GraspClass.STABLE


def test_defaults_sit_well_above_the_creep_floor():
    cfg = TruthClassConfig()
    creep_floor_mm = 0.155 * 4.0  # facts.md's fastest creep over the ~4 s of the 4 actions
    assert cfg.slip_slide_mm >= 5 * creep_floor_mm
    assert cfg.slip_slide_mm > 2 * 2.2  # twice the slide of a centred stable grasp


def test_vectorized_over_leading_dims_equals_one_by_one():
    rng = np.random.default_rng(0)
    n = 60
    lifted = rng.random(n) < 0.7
    drop = np.where(lifted, rng.choice([-1, -1, 1, 2, 3, 4], n), rng.choice([-1, 0], n))
    small = rng.random((n, 1)) < 0.5  # half the grasps well within both thresholds
    rot = rng.uniform(0, 20, (n, 4)) * np.where(small, 0.4, 1.0)
    slide = rng.uniform(0, 8, (n, 4)) * np.where(small, 0.5, 1.0)
    rot[~lifted] = np.nan
    slide[~lifted] = np.nan
    for i in range(n):
        if drop[i] >= 1:
            rot[i, drop[i] - 1 :] = np.nan
            slide[i, drop[i] - 1 :] = np.nan
    flat = truth_class(lifted, drop, rot, slide)
    assert flat.shape == (n,) and flat.dtype == np.int64
    each = [one(lifted[i], drop[i], rot[i], slide[i]) for i in range(n)]
    np.testing.assert_array_equal(flat, each)
    grid = truth_class(lifted.reshape(6, 10), drop.reshape(6, 10), rot.reshape(6, 10, 4), slide.reshape(6, 10, 4))
    np.testing.assert_array_equal(grid.ravel(), flat)
    assert set(np.unique(flat)) == {0, 1, 2, 3}


def test_truth_objects_from_the_simulator_are_accepted():
    held = Truth(
        True, "box", -1, np.array([0.0, 0.0, 0.1, 0.1]), np.array([0.5, 1.0, 1.3, 1.4]), 0.05, np.ones(5, bool)
    )
    fell = Truth(
        True,
        "box",
        2,
        np.array([3.0, np.nan, np.nan, np.nan]),
        np.array([4.0, np.nan, np.nan, np.nan]),
        0.1,
        np.array([True, True, False, False, False]),
    )
    miss = Truth(False, "", -1, np.full(4, np.nan), np.full(4, np.nan), float("nan"), np.zeros(5, bool))
    assert int(truth_class_of(held)) == GraspClass.STABLE
    np.testing.assert_array_equal(truth_class_of([held, fell, miss]), [3, 1, 0])
    assert truth_class_of([]).shape == (0,)


@pytest.mark.parametrize(
    "args, message",
    [
        ((True, 0, [0.0] * 4, [0.0] * 4), "lifted and lost during the lift"),
        ((False, 2, NAN4, NAN4), "not lifted cannot drop"),
        ((True, 5, [0.0] * 4, [0.0] * 4), "drop_phase must be in -1..4, got 5"),
        ((True, -1, [0.0, np.nan, 0.0, 0.0], [0.0] * 4), "rotation_deg of a held grasp must be finite"),
        ((True, -1, [0.0] * 4, [0.0, 0.0, -1.0, 0.0]), "slide_mm of a held grasp must be finite and >= 0"),
        ((True, -1, [0.0] * 3, [0.0] * 4), "rotation_deg must have shape (4,)"),
    ],
)
def test_inconsistent_or_malformed_truth_raises_a_one_line_input_error(args, message):
    with pytest.raises(InputError, match=r".*") as err:
        one(*args)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_wrong_types_and_mismatched_shapes_raise():
    with pytest.raises(InputError, match="lifted must be booleans"):
        truth_class(np.array([1]), np.array([-1]), np.zeros((1, 4)), np.zeros((1, 4)))
    with pytest.raises(InputError, match="drop_phase must be integers"):
        truth_class(np.array([True]), np.array([-1.0]), np.zeros((1, 4)), np.zeros((1, 4)))
    with pytest.raises(InputError, match="does not match lifted shape"):
        truth_class(np.array([True, True]), np.array([-1]), np.zeros((2, 4)), np.zeros((2, 4)))


@pytest.mark.parametrize("field", ["slip_slide_mm", "slip_rotation_deg"])
@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_config_rejects_non_positive_or_non_finite_thresholds(field, bad):
    with pytest.raises(InputError, match=field):
        TruthClassConfig(**{field: bad})


def test_config_is_frozen_and_serializable():
    cfg = TruthClassConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.slip_slide_mm = 1.0  # type: ignore[misc]
    assert TruthClassConfig(**cfg.to_dict()) == cfg
