"""Compute one shard: place and image its scenes, sample grasps, run the trials batched, score.

A ``ShardWorker`` lives in one process (or Ray actor) and keeps the compiled ``Cell`` of each
object combination it has met, so a worker compiles each model once. Registered objects come
from the registry, user meshes are rebuilt from the bytes in the config (``MeshSpec.build``).
"""

from __future__ import annotations

import json
import resource
import time
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from bayesgrasp.core.errors import InputError, SimulationError
from bayesgrasp.datagen import schema
from bayesgrasp.datagen.config import DatagenConfig
from bayesgrasp.datagen.plan import SceneSpec, ShardSpec
from bayesgrasp.datagen.sampling import (
    object_frame,
    sample_authors_grasps,
    sample_dense_grasps,
    sample_grasps,
    sample_window_grasps,
)

MAX_CACHED_CELLS = 16
"""Compiled cells a worker keeps (object combinations; least recently used dropped)."""


@dataclass(frozen=True)
class ShardResult:
    """The rows of one shard: ``scenes`` and ``grasps`` map field -> array (schema.py fields;
    ``scene_index`` local to the shard). Also: wall time [s], trials run, the worker's peak
    RSS [KiB] and the placement attempts that did not settle."""

    index: int
    scenes: dict
    grasps: dict
    wall_s: float
    n_trials: int
    peak_rss_kib: int
    failed_placements: int

    def class_counts(self) -> np.ndarray:
        """(4,) valid grasps per class (failure, falling, slippery, stable)."""
        g = self.grasps
        return np.bincount(g["class"][g["valid"]].astype(np.int64), minlength=4)


class ShardWorker:
    """Computes shards of one config; see the module docstring."""

    def __init__(self, cfg: DatagenConfig, nthread: int = 1) -> None:
        self.cfg = cfg
        self.nthread = int(nthread)  # threads of each trial batch (results do not depend on it)
        self._cells: OrderedDict[tuple[str, ...], object] = OrderedDict()
        self._meshes: dict[str, object] = {}  # user-mesh ObjectModels, built once from the config's bytes

    def _object(self, name: str):
        if self.cfg.mesh(name) is None:
            return self.cfg.build_object(name)
        if name not in self._meshes:
            self._meshes[name] = self.cfg.build_object(name)
        return self._meshes[name]

    def _cell(self, names: tuple[str, ...]):
        from bayesgrasp.sim import Cell

        if names in self._cells:
            self._cells.move_to_end(names)
            return self._cells[names]
        cell = Cell([self._object(n) for n in names], self.cfg.cell)
        self._cells[names] = cell
        while len(self._cells) > MAX_CACHED_CELLS:
            self._cells.popitem(last=False)
        return cell

    def warm(self) -> None:
        """Compile the cell of every single object of the config and open its renderer, so that
        the first shard costs no more than the others (pool workers do this on start)."""
        if self.cfg.objects_per_scene == 1:
            for name in self.cfg.objects:
                cell = self._cell((name,))
                cell.renderers.get(self.cfg.cell.camera.height_px, self.cfg.cell.camera.width_px)

    def _settled_scene(self, cell, spec: SceneSpec):
        """The first placement attempt that settles with the target visible; (scene, failures)."""
        last = ""
        for attempt in range(self.cfg.max_scene_attempts):
            seed = spec.placement_seed(self.cfg.seed, attempt)
            try:
                scene = cell.new_scene(seed)
                frame = object_frame(scene.object_mask, 1)
                return scene, frame, attempt
            except (SimulationError, InputError) as exc:
                last = str(exc)
        raise SimulationError(
            f"scene {spec.index} ({', '.join(spec.object_names)}): no placement settled in "
            f"{self.cfg.max_scene_attempts} attempts; last: {last}"
        )

    def _sample(self, sc: SceneSpec):
        """The scene's domain sample: drawn from its own stream with --randomize, else nominal."""
        from bayesgrasp.sim.randomize import DomainSample

        if self.cfg.randomize is None:
            return None, DomainSample.nominal(self.cfg.cell)
        sample = self.cfg.randomize.draw(sc.randomization_rng(self.cfg.seed))
        return sample, sample

    def run_shard(self, spec: ShardSpec) -> ShardResult:
        from contextlib import nullcontext

        from bayesgrasp.core.metric import score_tactile
        from bayesgrasp.sim import Grasp
        from bayesgrasp.sim.randomize import applied

        t0 = time.perf_counter()
        cfg = self.cfg
        cam = cfg.cell.camera
        scenes = schema.empty_rows(schema.SCENE_FIELDS, len(spec.scenes))
        scenes["object_poses"][:] = np.nan
        grasps = schema.empty_rows(schema.grasp_fields(cfg.sampling.scheme), spec.n_grasps)
        row, failed = 0, 0
        for j, sc in enumerate(spec.scenes):
            cell = self._cell(sc.object_names)
            sample, recorded = self._sample(sc)
            with applied(cell, sample) if sample is not None else nullcontext():
                scene, frame, attempts = self._settled_scene(cell, sc)
                if cfg.sampling.scheme == "authors":
                    uva = sample_authors_grasps(
                        scene.object_mask,
                        1,
                        sc.n_grasps,
                        sc.grasp_rng(cfg.seed),
                        cfg.sampling.window_px,
                        cam.width_px,
                        cam.height_px,
                    )
                elif cfg.sampling.scheme == "dense":
                    uva, window, candidate = sample_dense_grasps(
                        scene.object_mask, 1, sc.n_grasps, sc.grasp_rng(cfg.seed)
                    )
                    grasps["window"][row : row + sc.n_grasps] = window
                    grasps["candidate"][row : row + sc.n_grasps] = candidate
                elif cfg.sampling.scheme == "windows":
                    uva = sample_window_grasps(
                        scene.object_mask,
                        1,
                        sc.n_grasps,
                        sc.grasp_rng(cfg.seed),
                        cfg.sampling,
                        cam.width_px,
                        cam.height_px,
                    )
                else:
                    uva = sample_grasps(
                        frame, sc.n_grasps, sc.grasp_rng(cfg.seed), cfg.sampling, cam.width_px, cam.height_px
                    )
                seeds = sc.trial_seeds(cfg.seed)
                recs = cell.run_trials(
                    [scene] * sc.n_grasps,
                    [Grasp(float(u), float(v), float(a)) for u, v, a in uva],
                    seeds,
                    nthread=self.nthread,
                )
            failed += attempts
            scenes["rgb"][j] = scene.rgb
            scenes["depth"][j] = scene.depth
            scenes["object_mask"][j] = scene.object_mask
            scenes["object_names"][j] = json.dumps([str(n) for n in scene.object_names])
            scenes["object_poses"][j, : len(scene.object_names)] = scene.object_poses
            scenes["seed"][j] = scene.seed
            counts = np.stack([r.tactile_counts for r in recs]).astype(np.int32)
            metric = score_tactile(counts, cfg.metric)
            sl = slice(row, row + sc.n_grasps)
            grasps["scene_index"][sl] = j
            grasps["u_px"][sl], grasps["v_px"][sl], grasps["angle_deg"][sl] = uva[:, 0], uva[:, 1], uva[:, 2]
            grasps["pose_world"][sl] = np.stack([r.pose_world for r in recs])
            grasps["tactile_counts"][sl] = counts
            grasps["pad_channels"][sl] = np.stack([r.pad_channels for r in recs]).astype(np.float32)
            grasps["randomization"][sl] = recorded.as_array()
            grasps["score"][sl] = metric.score
            grasps["class"][sl] = metric.cls
            grasps["object_name"][sl] = [r.truth.grasped_object for r in recs]
            grasps["lifted"][sl] = [r.truth.lifted for r in recs]
            grasps["drop_phase"][sl] = [r.truth.drop_phase for r in recs]
            grasps["rotation_deg"][sl] = np.stack([r.truth.rotation_deg for r in recs])
            grasps["slide_mm"][sl] = np.stack([r.truth.slide_mm for r in recs])
            grasps["valid"][sl] = [r.valid for r in recs]
            grasps["invalid_reason"][sl] = [r.invalid_reason for r in recs]
            grasps["trial_seed"][sl] = seeds
            row += sc.n_grasps
        return ShardResult(
            index=spec.index,
            scenes=scenes,
            grasps=grasps,
            wall_s=time.perf_counter() - t0,
            n_trials=spec.n_grasps,
            peak_rss_kib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
            failed_placements=failed,
        )
