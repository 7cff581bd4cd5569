"""The grasp cell as a ``dm_env.Environment``: look at a seeded scene, choose one grasp, get its score.

An episode is one grasp. ``reset()`` places the object(s) of ``GraspEnvConfig.objects`` at a
seeded random pose, lets them settle and returns the global top-down view; ``step(action)``
runs the grasp ``(u_px, v_px, angle_deg)`` in that image with the full shake protocol
(``Cell.run_trial``) and returns the eq. 1 score as the reward, with the tactile image and the
simulator's truth in the observation of the last time step. A random agent::

    import numpy as np
    from bayesgrasp.sim.env import GraspEnv

    env = GraspEnv(seed=0)  # one object (the metal bar) at a seeded random pose per episode
    spec = env.action_spec()  # (u_px, v_px, angle_deg); bounds in spec.minimum, spec.maximum
    rng = np.random.default_rng(0)
    for episode in range(2):
        timestep = env.reset()  # observation: rgb, depth, object_mask (+ empty trial fields)
        v, u = np.nonzero(timestep.observation["object_mask"])
        k = rng.integers(len(u))  # a random pixel of the object, a random finger-line angle
        action = np.array([u[k], v[k], rng.uniform(0.0, 180.0)])
        timestep = env.step(action)  # close, lift, shake: the episode's only step
        assert timestep.last() and 0.0 <= timestep.reward <= 1.0
        print(episode, timestep.reward, timestep.observation["truth_class"])

Observation (``observation_spec()``, a dict of arrays):

- ``rgb`` (300, 400, 3) uint8, ``depth`` (300, 400) float32 [m] (camera-axis depth),
  ``object_mask`` (300, 400) uint8 (0 table, k object k-1 of ``objects``): the scene's global
  image, taken once with the arm out of view; the same in both time steps of an episode.
- the trial, after ``step`` (at ``reset``: the values of "no trial yet"): ``tactile_counts``
  (5, 5) int32 raw counts (rows: after the lift, after each of the 4 actions; zeros),
  ``lifted`` bool (False), ``drop_phase`` int8 (-1 never dropped, 0 lift, k action k; -1),
  ``rotation_deg`` and ``slide_mm`` (4,) float32 in the grip after each action (NaN once
  dropped; NaN), ``grasped_object`` int8 (the index in ``objects`` of the object between the
  fingers at closing, -1 none; -1), ``valid`` bool (False: the simulation went unstable, or no
  trial yet), ``truth_class`` int8 (the class the truth gives, ``core.truth_class``; -1 when
  not valid).

Action (``action_spec()``): float64 ``(u_px, v_px, angle_deg)``, a ``dm_env.specs.BoundedArray``
with u in [0, W - 1], v in [0, H - 1] [px] of the global image and the finger-line angle in
[0, 180] deg from +u towards -v (docs/dataset_schema.md's conventions; 180 is the same grasp as
0). An action outside the bounds raises ``InputError`` naming the bad value.

Reward: the eq. 1 score in [0, 1] (``core.metric.score_tactile`` with ``GraspEnvConfig.metric``);
0 when the simulation went unstable (``valid`` False): an unstable trial is never scored as a
grasp. The episode ends after the step (``dm_env.termination``, discount 0); a ``step`` after
the last time step starts a new episode, as dm_env specifies.

Seeds: episode ``e`` of ``GraspEnv(seed=s)`` draws its placement from
``SeedSequence(s, spawn_key=(e, 0, attempt))`` (a new attempt only when the previous placement
did not settle) and its trial seed (tactile noise) from ``SeedSequence(s, spawn_key=(e, 1))``:
the same seed gives the same scenes, and the same actions the same rewards.

Why MjSpec, not dm_control's composer or PyMJCF: the cell is composed in ``sim/scene.py`` with
``mujoco.MjSpec``, MuJoCo's native editing API (about 100 times faster than PyMJCF at building
a model), and compiled once per object set with names resolved to ids once; trials run many at
a time in ``mujoco.batch``, which composer's ``Physics``/``Task`` loop has no counterpart for.
What dm_control gives the rest of its ecosystem is the ``dm_env`` interface, so the cell
implements that interface directly (docs/design-notes/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import dm_env
import numpy as np
from dm_env import specs

from bayesgrasp.core.constants import N_ACTIONS, TACTILE_IMAGE_SHAPE
from bayesgrasp.core.errors import InputError, SimulationError
from bayesgrasp.core.metric import MetricConfig, score_tactile
from bayesgrasp.core.truth_class import TruthClassConfig, truth_class_of
from bayesgrasp.sim.cell import Cell, CellConfig
from bayesgrasp.sim.record import DROP_NONE, Grasp, Scene, TrialRecord
from bayesgrasp.sim.tactile import COUNTS_MAX

DEFAULT_OBJECT = "metal_bar"
"""The default object: the paper's known metal bar, 130 mm long, whose grasps range from stable
near its centre of mass to slipping and falling near its ends."""

_SCENE_STREAM, _TRIAL_STREAM = 0, 1
_NO_CLASS = -1


@dataclass(frozen=True)
class GraspEnvConfig:
    """What the environment simulates; saved with any output made with it.

    objects: registered object names placed together in every scene (1 to 5; ``bayesgrasp
    objects list``). cell: the simulated cell. metric: the eq. 1 thresholds of the reward.
    truth: the thresholds of ``truth_class``. max_scene_attempts: placements tried per reset
    before giving up when they do not settle.
    """

    objects: tuple[str, ...] = (DEFAULT_OBJECT,)
    cell: CellConfig = field(default_factory=CellConfig)
    metric: MetricConfig = field(default_factory=MetricConfig)
    truth: TruthClassConfig = field(default_factory=TruthClassConfig)
    max_scene_attempts: int = 10

    def __post_init__(self) -> None:
        from bayesgrasp.sim.objects.registry import object_set_of

        if isinstance(self.objects, str) or not 1 <= len(self.objects) <= 5:
            raise InputError(f"objects must name 1 to 5 registered objects, got {self.objects!r}")
        object.__setattr__(self, "objects", tuple(self.objects))
        if len(set(self.objects)) != len(self.objects):
            raise InputError(f"objects must not repeat a name, got {', '.join(self.objects)}")
        for name in self.objects:
            object_set_of(name)  # UnknownNameError listing the valid names
        m = self.max_scene_attempts
        if not (isinstance(m, int) and not isinstance(m, bool) and m >= 1):
            raise InputError(f"max_scene_attempts must be an integer >= 1, got {m!r}")


def _seed(seed: int, *key: int) -> int:
    return int(np.random.SeedSequence(seed, spawn_key=key).generate_state(1, np.uint32)[0])


class GraspEnv(dm_env.Environment):
    """The grasp cell as a one-step episodic ``dm_env.Environment``; see the module docstring."""

    def __init__(self, config: GraspEnvConfig | None = None, seed: int = 0, world: str | None = None) -> None:
        """``config`` (default ``GraspEnvConfig()``), or ``world``: a named world's cell
        (``sim/worlds.py``) with the default objects; giving both is refused."""
        import dataclasses

        from bayesgrasp.sim.objects.registry import get_object
        from bayesgrasp.sim.worlds import DEFAULT_WORLD, get_world

        if config is not None and world is not None:
            raise InputError("give GraspEnv a config or a world, not both (GraspEnvConfig(cell=get_world(name).cell))")
        self.world = world or (DEFAULT_WORLD if config is None else "")
        if config is None:
            config = dataclasses.replace(GraspEnvConfig(), cell=get_world(self.world).cell)

        if not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
            raise InputError(f"seed must be an integer >= 0, got {seed!r}")
        self.config = config
        self.seed = int(seed)
        self._cell = Cell([get_object(n) for n in config.objects], config.cell)
        cam = config.cell.camera
        self._width_px, self._height_px = int(cam.width_px), int(cam.height_px)
        self._episode = -1
        self._scene: Scene | None = None
        self._trial_seed = 0
        self._reset_next_step = True

    # ------------------------------------------------------------------ specs
    def action_spec(self) -> specs.BoundedArray:
        return specs.BoundedArray(
            shape=(3,),
            dtype=np.float64,
            minimum=np.array([0.0, 0.0, 0.0]),
            maximum=np.array([self._width_px - 1.0, self._height_px - 1.0, 180.0]),
            name="grasp_u_px_v_px_angle_deg",
        )

    def reward_spec(self) -> specs.BoundedArray:
        return specs.BoundedArray(shape=(), dtype=np.float64, minimum=0.0, maximum=1.0, name="score")

    def observation_spec(self) -> dict[str, specs.Array]:
        h, w = self._height_px, self._width_px
        n = len(self.config.objects)
        return {
            "rgb": specs.Array((h, w, 3), np.uint8, name="rgb"),
            "depth": specs.Array((h, w), np.float32, name="depth"),
            "object_mask": specs.BoundedArray((h, w), np.uint8, 0, n, name="object_mask"),
            "tactile_counts": specs.BoundedArray(TACTILE_IMAGE_SHAPE, np.int32, 0, COUNTS_MAX, name="tactile_counts"),
            "lifted": specs.Array((), bool, name="lifted"),
            "drop_phase": specs.BoundedArray((), np.int8, DROP_NONE, N_ACTIONS, name="drop_phase"),
            "rotation_deg": specs.Array((N_ACTIONS,), np.float32, name="rotation_deg"),
            "slide_mm": specs.Array((N_ACTIONS,), np.float32, name="slide_mm"),
            "grasped_object": specs.BoundedArray((), np.int8, -1, n - 1, name="grasped_object"),
            "valid": specs.Array((), bool, name="valid"),
            "truth_class": specs.BoundedArray((), np.int8, _NO_CLASS, 3, name="truth_class"),
        }

    # ------------------------------------------------------------------ episodes
    def reset(self) -> dm_env.TimeStep:
        """A new episode: a new seeded scene, settled and imaged; the FIRST time step."""
        self._episode += 1
        self._scene = self._new_scene()
        self._trial_seed = _seed(self.seed, self._episode, _TRIAL_STREAM)
        self._reset_next_step = False
        return dm_env.restart(self._observation(self._scene, None))

    def step(self, action) -> dm_env.TimeStep:
        """Run the grasp ``action`` = (u_px, v_px, angle_deg); the LAST time step, reward = score."""
        if self._reset_next_step:
            return self.reset()
        u, v, angle = self._check_action(action)
        rec = self._cell.run_trial(self._scene, Grasp(u, v, angle), seed=self._trial_seed)
        reward = float(score_tactile(rec.tactile_counts, self.config.metric).score) if rec.valid else 0.0
        self._reset_next_step = True
        return dm_env.termination(reward=reward, observation=self._observation(self._scene, rec))

    def _new_scene(self) -> Scene:
        last = ""
        for attempt in range(self.config.max_scene_attempts):
            try:
                return self._cell.new_scene(_seed(self.seed, self._episode, _SCENE_STREAM, attempt))
            except SimulationError as exc:
                last = str(exc)
        raise SimulationError(
            f"episode {self._episode}: no placement of {', '.join(self.config.objects)} settled in "
            f"{self.config.max_scene_attempts} attempts; last: {last}"
        )

    def _check_action(self, action) -> tuple[float, float, float]:
        spec = self.action_spec()
        a = np.asarray(action, dtype=np.float64) if np.ndim(action) else None
        allowed = (
            f"(u_px, v_px, angle_deg) with u in [0, {spec.maximum[0]:g}], v in [0, {spec.maximum[1]:g}] px "
            "and angle in [0, 180] deg"
        )
        if a is None or a.shape != (3,):
            raise InputError(f"the action must be {allowed}, got {action!r}")
        bad = ~np.isfinite(a) | (a < spec.minimum) | (a > spec.maximum)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise InputError(f"the action must be {allowed}; got {('u_px', 'v_px', 'angle_deg')[k]} = {float(a[k])!r}")
        return float(a[0]), float(a[1]), float(a[2])

    def _observation(self, scene: Scene, rec: TrialRecord | None) -> dict[str, np.ndarray]:
        obs = {"rgb": scene.rgb, "depth": scene.depth, "object_mask": scene.object_mask}
        if rec is None:
            obs.update(
                tactile_counts=np.zeros(TACTILE_IMAGE_SHAPE, np.int32),
                lifted=np.array(False),
                drop_phase=np.array(DROP_NONE, np.int8),
                rotation_deg=np.full(N_ACTIONS, np.nan, np.float32),
                slide_mm=np.full(N_ACTIONS, np.nan, np.float32),
                grasped_object=np.array(-1, np.int8),
                valid=np.array(False),
                truth_class=np.array(_NO_CLASS, np.int8),
            )
            return obs
        t = rec.truth
        names = self.config.objects
        cls = int(truth_class_of(t, self.config.truth)) if rec.valid else _NO_CLASS
        obs.update(
            tactile_counts=np.asarray(rec.tactile_counts, np.int32),
            lifted=np.array(bool(t.lifted)),
            drop_phase=np.array(int(t.drop_phase), np.int8),
            rotation_deg=np.asarray(t.rotation_deg, np.float32),
            slide_mm=np.asarray(t.slide_mm, np.float32),
            grasped_object=np.array(names.index(t.grasped_object) if t.grasped_object in names else -1, np.int8),
            valid=np.array(bool(rec.valid)),
            truth_class=np.array(cls, np.int8),
        )
        return obs
