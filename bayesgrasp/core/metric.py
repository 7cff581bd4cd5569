"""The tactile grasp quality metric of eq. 1 (paper, Sec. III.A) and its four classes.

Input: tactile images of shape ``(..., 5, 5)`` in TakkStrip counts. Rows are time: row 0 is read
after the lift, before the actions; rows 1-4 after each of the 4 shake actions. Columns are the
5 taxels of the strip, in order along the strip (8 mm apart). Values are 10-bit counts relative
to the unloaded strip (0 = nothing pressing on the taxel, up to 1023 = saturated); floats are
accepted. Output: a score in [0, 1] and a class id (0 failure, 1 falling, 2 slippery, 3 stable).

Eq. 1::

    score = 0                          if the grasp failed (nothing held after the lift)
          = 0.5 * i / 5                if a fall is detected; i = fall row (action 1..4)
          = 0.5 * exp(-x / 1000) + 0.5 otherwise; x = slip magnitude [counts]

Classes (paper, Sec. III.B, and ``docs/dataset_schema.md``): failure = score 0, falling (0, 0.5],
slippery (0.5, 0.85], stable (0.85, 1].

Choices the paper leaves open
-----------------------------
Each is made once, here; the thresholds live in :class:`MetricConfig`.

1. Time kernel ``[[+1], [-1]]`` (2 x 1, along time): ``D[k, j] = I[k, j] - I[k + 1, j]``, a 4 x 5
   matrix whose row k is what each taxel lost during action k + 1. Positive = pressure drop, so
   "largest" means "largest drop" without a sign flip.
2. The fall row ``i`` is the 1-based action (1..4) whose row of ``D`` has the largest *sum*: the
   action during which the strip lost the most total pressure. Summing the row (rather than
   taking the largest single entry) cancels a slip, which moves pressure between taxels without
   losing it, so an earlier slip cannot be mistaken for the moment of the fall. One-based ``i``
   keeps every fall score (0.1, 0.2, 0.3, 0.4) above failure (0) and makes a later fall score
   higher (the grasp survived more actions). The largest fall score is 0.4.
3. Ties between rows go to the earliest action: the object was already being lost then; it is
   also the conservative (lower) score.
4. Failure: the row-0 total (sum of the 5 taxels) is below ``failure_total_counts`` (10 counts, a
   few counts of sensor noise on 5 taxels): nothing is held after the lift. An object dropped
   during the lift is therefore a failure, not a fall.
5. Fall: some later row's total is below ``fall_fraction`` (0.3) of the row-0 total. A fall
   empties the strip; shaking changes the grip force and a slip shifts the load, but neither
   removes most of it. A rule on totals (not on one taxel's drop) keeps slips, which can drop
   one taxel by hundreds of counts, out of the falling class.
6. Space kernel ``[[+1, -1], [-1, +1]]`` (2 x 2 over time and neighbouring taxels):
   ``S[k, j] = (I[k, j] - I[k, j+1]) - (I[k+1, j] - I[k+1, j+1]) = D[k, j] - D[k, j+1]``, the
   change of the spatial gradient between two consecutive readings. It is zero when the whole
   strip loads or unloads uniformly (a grip-force change), and large when pressure moves from
   one taxel to another (a slip). Sign: positive when pressure moves towards higher taxel
   indices; ``x`` takes absolute values, so the sign only matters to readers of ``S``.
7. ``x = sum |S|`` over the 4 x 4 matrix, in counts, divided by ``slip_scale_counts`` (1000, the
   paper's constant). A load of ``a`` counts moving between two taxels gives ``x`` between
   ``2a`` (taxel 0 to taxel 4) and ``4a`` (between two inner taxels); moving from taxel 0 to
   taxel 1 or taxel 2 gives ``3a``. Stable (score > 0.85) means ``x < 1000 ln(1/0.7) = 356.7``.
8. Classes come from the score alone (:func:`classify`), as in the dataset schema. With the
   default config they always agree with the branch taken: a fall scores at most 0.4, and no
   fall scores more than 0.5 because ``x <= 16 * 2 * 1023`` keeps ``exp(-x / 1000) > 0``.
9. Input checks: finite, in ``[0, max_count]`` (10-bit: 1023), shape ``(..., 5, 5)``; anything
   else raises :class:`bayesgrasp.core.errors.InputError`. Saturated taxels clip at 1023 and hide the slips
   under them; the sensor calibration should keep grasps below saturation.
10. Every intermediate is computed for every image; only the branch picked by ``failed`` and
    ``fell`` enters the score. ``fall_row`` is 0 when no fall was detected.
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass
from typing import Any

import numpy as np

from bayesgrasp.core import fpmath
from bayesgrasp.core.constants import CLASS_NAMES, FALLING_MAX_SCORE, STABLE_MIN_SCORE
from bayesgrasp.core.constants import N_READS as N_ROWS
from bayesgrasp.core.constants import TACTILE_IMAGE_SHAPE as IMAGE_SHAPE
from bayesgrasp.core.errors import InputError, check_positive, check_range
from bayesgrasp.core.options import option

TIME_KERNEL = ((1.0,), (-1.0,))  # 2 x 1 along time: earlier minus later (positive = drop)
SPACE_KERNEL = ((1.0, -1.0), (-1.0, 1.0))  # 2 x 2: change of the spatial gradient in time


class GraspClass(enum.IntEnum):
    """Grasp classes of Sec. III.B; the ids are those stored in the dataset (``/grasps/class``)."""

    FAILURE = 0  # score 0
    FALLING = 1  # (0, 0.5]
    SLIPPERY = 2  # (0.5, 0.85]
    STABLE = 3  # (0.85, 1]


assert CLASS_NAMES == tuple(c.name.lower() for c in GraspClass)  # the ids of core.constants.CLASS_NAMES


@dataclass(frozen=True)
class MetricConfig:
    """Every threshold of the metric. ``MetricConfig()`` is the default used everywhere.

    Attributes:
        failure_total_counts: the grasp failed if the row-0 total (5 taxels) is below this
            [counts]. Default 10: a few counts of noise on 5 taxels, well below any held object.
        fall_fraction: a fall is detected if the total after any action is below this
            fraction of the row-0 total [1], in (0, 1). Default 0.3.
        slip_scale_counts: the 1000 of eq. 1: ``x`` is divided by it [counts]. Default 1000.
        stable_min_score: scores above this are stable, at or below slippery [1], in
            [0.5, 1). Default 0.85 (Sec. III.B; also the policy's threshold in Sec. IV).
        max_count: largest allowed reading [counts]. Default 1023 (10-bit).
    """

    failure_total_counts: float = option(10.0, "failed if the row-0 total (5 taxels) is below this [counts]")
    fall_fraction: float = option(0.3, "fall if a later row's total is below this fraction of row 0's, in (0, 1)")
    slip_scale_counts: float = option(1000.0, "the 1000 of eq. 1: x is divided by it [counts]")
    stable_min_score: float = option(STABLE_MIN_SCORE, "scores above this are stable, in [0.5, 1)")
    max_count: float = option(1023.0, "largest allowed reading [counts]")

    def __post_init__(self) -> None:
        checks = {
            "failure_total_counts": check_positive("failure_total_counts", self.failure_total_counts, "counts"),
            "fall_fraction": check_range("fall_fraction", self.fall_fraction, 0.0, 1.0),
            "slip_scale_counts": check_positive("slip_scale_counts", self.slip_scale_counts, "counts"),
            "stable_min_score": check_range("stable_min_score", self.stable_min_score, FALLING_MAX_SCORE, 1.0),
            "max_count": check_positive("max_count", self.max_count, "counts"),
        }
        if not 0.0 < checks["fall_fraction"] < 1.0:
            raise InputError(f"fall_fraction must be in (0, 1), got {self.fall_fraction!r}")
        if checks["stable_min_score"] >= 1.0:
            raise InputError(f"stable_min_score must be in [0.5, 1), got {self.stable_min_score!r}")
        for name, value in checks.items():  # store plain floats
            object.__setattr__(self, name, value)

    def to_dict(self) -> dict[str, float]:
        """The config as a JSON-ready dict (saved next to every output scored with it)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> MetricConfig:
        """Build from a dict such as :meth:`to_dict` wrote; unknown keys raise InputError."""
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(data) - set(names))
        if unknown:
            raise InputError(f"unknown metric config key(s) {', '.join(unknown)}; valid keys: {', '.join(names)}")
        return cls(**data)


@dataclass(frozen=True)
class MetricResult:
    """Scores of tactile images of shape ``(..., 5, 5)``; every field has shape ``(...)``.

    Attributes:
        score: eq. 1 score in [0, 1], float64.
        cls: class id 0..3 (:class:`GraspClass`), int64.
        fall_row: the fall row ``i``, the action 1..4 during which the strip lost the most
            total pressure; 0 when no fall was detected. int64.
        slip_x: ``x`` of eq. 1, sum of |space-kernel response| [counts], float64; computed for
            every image, used only where neither ``failed`` nor ``fell``.
        fell: a fall was detected (and the grasp did not fail), bool.
        failed: nothing was held after the lift, bool.

    The arrays are read-only.
    """

    score: np.ndarray
    cls: np.ndarray
    fall_row: np.ndarray
    slip_x: np.ndarray
    fell: np.ndarray
    failed: np.ndarray

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = np.array(getattr(self, f.name))  # a private copy, then frozen
            value.setflags(write=False)
            object.__setattr__(self, f.name, value)

    @property
    def class_name(self) -> np.ndarray:
        """Class names (``CLASS_NAMES``), shape ``(...)``."""
        return np.asarray(CLASS_NAMES, dtype=object)[self.cls]


DEFAULT_CONFIG = MetricConfig()


def _where(index: tuple[int, ...]) -> str:
    """'image 3, row 1, taxel 2' (0-based) for an index into an array of shape (..., 5, 5)."""
    *lead, row, taxel = (int(v) for v in index)
    at = f"row {row}, taxel {taxel}"
    if not lead:
        return at
    image = lead[0] if len(lead) == 1 else tuple(lead)
    return f"image {image}, {at}"


def validate_images(images: Any, config: MetricConfig = DEFAULT_CONFIG) -> np.ndarray:
    """Check tactile images and return them as a C-contiguous float64 array of shape (..., 5, 5).

    Raises:
        InputError: non-numeric values, a shape whose last two dims are not (5, 5), or a value
            that is not finite or not in ``[0, config.max_count]`` counts (named with its place).
    """
    allowed = f"counts must be finite numbers in [0, {config.max_count:g}]"
    try:
        a = np.asarray(images)
    except (ValueError, TypeError) as exc:  # ragged nested lists
        raise InputError(f"tactile images must be a regular array of shape (..., 5, 5) [counts]: {exc}") from None
    if a.dtype.kind not in "iuf":
        raise InputError(f"tactile {allowed}; got values of type {a.dtype}")
    if a.ndim < 2 or a.shape[-2:] != IMAGE_SHAPE:
        raise InputError(
            "tactile images must have shape (..., 5, 5) (rows: 5 readings in time, "
            f"columns: 5 taxels), got shape {a.shape}"
        )
    a = np.ascontiguousarray(a, dtype=np.float64)
    for bad, what in (
        (~np.isfinite(a), "non-finite value"),
        (a < 0, "negative value"),
        (a > config.max_count, "value above the sensor range"),
    ):
        if bad.any():
            index = tuple(np.argwhere(bad)[0])
            raise InputError(f"tactile {allowed}; got {what} {float(a[index])!r} at {_where(index)}")
    return a


def time_kernel_response(images: np.ndarray) -> np.ndarray:
    """Valid correlation with ``TIME_KERNEL``: ``D[..., k, j] = I[..., k, j] - I[..., k+1, j]``.

    Args:
        images: validated tactile images (..., 5, 5) [counts].
    Returns:
        (..., 4, 5) [counts]; row k is what each taxel lost during action k + 1 (> 0: drop).
    """
    return images[..., :-1, :] - images[..., 1:, :]


def space_kernel_response(images: np.ndarray) -> np.ndarray:
    """Valid correlation with ``SPACE_KERNEL``: the change of the spatial gradient in time.

    ``S[..., k, j] = I[k, j] - I[k, j+1] - I[k+1, j] + I[k+1, j+1]``; > 0 when pressure moves
    from taxel j to taxel j + 1 during action k + 1.

    Args:
        images: validated tactile images (..., 5, 5) [counts].
    Returns:
        (..., 4, 4) [counts].
    """
    d = time_kernel_response(images)
    return d[..., :, :-1] - d[..., :, 1:]


def classify(score: Any, config: MetricConfig = DEFAULT_CONFIG) -> np.ndarray:
    """Class ids (``GraspClass``) of scores in [0, 1]: 0 if score == 0, 1 up to 0.5, 2 up to
    ``config.stable_min_score`` (0.85), 3 above. Returns int64 of the score's shape."""
    s = np.asarray(score, dtype=np.float64)
    bad = ~(np.isfinite(s) & (s >= 0.0) & (s <= 1.0))
    if bad.any():
        raise InputError(f"scores must be in [0, 1], got {float(s[tuple(np.argwhere(bad)[0])])!r}")
    return np.select(
        [s == 0.0, s <= FALLING_MAX_SCORE, s <= config.stable_min_score],
        [GraspClass.FAILURE, GraspClass.FALLING, GraspClass.SLIPPERY],
        default=GraspClass.STABLE,
    ).astype(np.int64)


def score_tactile(images: Any, config: MetricConfig = DEFAULT_CONFIG) -> MetricResult:
    """Eq. 1 on tactile images of shape (..., 5, 5) [counts]; see the module docstring.

    Vectorized over the leading dims: the result for a batch equals the results per image.

    Raises:
        InputError: see :func:`validate_images`.
    """
    a = validate_images(images, config)
    total = a.sum(axis=-1)  # (..., 5) strip total per reading [counts]
    failed = total[..., 0] < config.failure_total_counts
    fell = ~failed & (total[..., 1:].min(axis=-1) < config.fall_fraction * total[..., 0])

    row_drop = time_kernel_response(a).sum(axis=-1)  # (..., 4) total lost per action [counts]
    fall_row = np.where(fell, np.argmax(row_drop, axis=-1) + 1, 0)  # argmax: first on ties

    # Two reductions over contiguous last axes: same summation order for any batch shape.
    slip_x = np.abs(space_kernel_response(a)).sum(axis=-1).sum(axis=-1)

    falling_score = FALLING_MAX_SCORE * fall_row / N_ROWS  # 0.5 * i / 5
    slip_score = 0.5 * fpmath.exp(-slip_x / config.slip_scale_counts) + 0.5
    score = np.where(failed, 0.0, np.where(fell, falling_score, slip_score))
    return MetricResult(
        score=score,
        cls=classify(score, config),
        fall_row=fall_row.astype(np.int64),
        slip_x=slip_x,
        fell=fell,
        failed=failed,
    )


# ----------------------------------------------------------------------------- twist variant
PAD_CHANNEL_TWIST = 2  # column of twist_n_mm in bayesgrasp.sim.record.PAD_CHANNELS


@dataclass(frozen=True)
class TwistMetricConfig:
    """The twist variant of eq. 1 (:func:`score_tactile_twist`).

    twist_counts_per_nmm: counts of slip magnitude per N mm of change of the strip pad's
      twisting moment between consecutive reads. Default 25, the best balanced accuracy against
      the simulated truth at counts_per_n 16 (``python -m bayesgrasp.benchmarks.tactile_calibration
      --preset paper``, seed 1, 500 trials: balanced accuracy 0.874 against eq. 1's 0.840,
      slippery recall 0.84 against 0.59, stable recall 0.83 against 0.95).
    """

    twist_counts_per_nmm: float = 25.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "twist_counts_per_nmm",
            check_positive("twist_counts_per_nmm", self.twist_counts_per_nmm, "counts/(N mm)"),
        )

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)


DEFAULT_TWIST_CONFIG = TwistMetricConfig()


def score_tactile_twist(
    images: Any,
    pad_channels: Any,
    config: MetricConfig = DEFAULT_CONFIG,
    twist: TwistMetricConfig = DEFAULT_TWIST_CONFIG,
) -> MetricResult:
    """Eq. 1 with the twist channel: x += twist_counts_per_nmm * sum_k |twist_{k+1} - twist_k|.

    images: (..., 5, 5) counts; pad_channels: (..., 5, 4) (``PAD_CHANNELS``), NaN read as 0.
    Failure and falls are eq. 1's; only the slip magnitude of held grasps changes.
    """
    base = score_tactile(images, config)
    pc = np.asarray(pad_channels, dtype=np.float64)
    if pc.shape[-2:] != (N_ROWS, 4) or pc.shape[:-2] != base.score.shape:
        raise InputError(f"pad_channels must have shape {base.score.shape + (N_ROWS, 4)}, got {pc.shape}")
    tw = np.nan_to_num(pc[..., PAD_CHANNEL_TWIST], nan=0.0)
    x = base.slip_x + twist.twist_counts_per_nmm * np.abs(np.diff(tw, axis=-1)).sum(axis=-1)
    slip_score = 0.5 * fpmath.exp(-x / config.slip_scale_counts) + 0.5
    score = np.where(base.failed, 0.0, np.where(base.fell, FALLING_MAX_SCORE * base.fall_row / N_ROWS, slip_score))
    return MetricResult(
        score=score,
        cls=classify(score, config),
        fall_row=base.fall_row,
        slip_x=x,
        fell=base.fell,
        failed=base.failed,
    )
