"""Engines: who computes the shards. Each yields ``ShardResult``s as they finish (any order);
the caller writes them. A shard's content never depends on the engine or the worker count.

- ``inline``: this process, one ``ShardWorker`` (``workers == 1`` with the local engine);
- ``local``: ``workers`` processes (multiprocessing "spawn": a fresh interpreter, nothing
  inherited), each building its own ``ShardWorker`` once and pulling shard indices from a queue;
- ``ray``: ``workers`` Ray actors, each a ``ShardWorker``, on a local Ray instance or the
  cluster at ``address``. Results travel back through Ray's object store, so the workers need
  the ``bayesgrasp`` package installed but no shared file system.
"""

from __future__ import annotations

import multiprocessing as mp
import queue
import traceback
from typing import Iterator

from datagen.config import DatagenConfig, RunOptions
from datagen.plan import ShardSpec
from datagen.worker import ShardResult, ShardWorker
from sim.errors import BayesgraspError, InputError, SimulationError

POLL_S = 1.0
"""How often an idle local worker checks that its parent is still alive [s]."""


def run_shards(cfg: DatagenConfig, specs: list[ShardSpec], opts: RunOptions) -> Iterator[ShardResult]:
    """Compute ``specs`` with the engine of ``opts``; yields results as they finish."""
    if not specs:
        return iter(())
    if opts.engine == "ray":
        return _ray(cfg, specs, opts)
    if opts.workers == 1:
        return _inline(cfg, specs)
    return _local(cfg, specs, min(opts.workers, len(specs)))


def _inline(cfg: DatagenConfig, specs: list[ShardSpec]) -> Iterator[ShardResult]:
    worker = ShardWorker(cfg)
    for spec in specs:
        yield worker.run_shard(spec)


def _local_worker(cfg: DatagenConfig, specs: dict, tasks, results) -> None:
    """Body of a local worker process: shard indices in, results (or the error) out.

    Ctrl-C is left to the parent, which stops the workers itself."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    worker = ShardWorker(cfg)
    parent = mp.parent_process()
    while True:
        try:
            index = tasks.get(timeout=POLL_S)
        except queue.Empty:
            if parent is not None and not parent.is_alive():
                return
            continue
        if index is None:
            return
        try:
            results.put(("ok", worker.run_shard(specs[index])))
        except Exception as exc:  # sent to the parent, which raises it
            kind = "input" if isinstance(exc, InputError) else "sim" if isinstance(exc, BayesgraspError) else "bug"
            results.put((kind, f"shard {index}: {exc}" if kind != "bug" else traceback.format_exc()))
            return


def _local(cfg: DatagenConfig, specs: list[ShardSpec], workers: int) -> Iterator[ShardResult]:
    ctx = mp.get_context("spawn")
    tasks, results = ctx.Queue(), ctx.Queue()
    for spec in specs:
        tasks.put(spec.index)
    for _ in range(workers):
        tasks.put(None)
    by_index = {s.index: s for s in specs}
    procs = [ctx.Process(target=_local_worker, args=(cfg, by_index, tasks, results), daemon=True) for _ in range(workers)]
    for p in procs:
        p.start()
    try:
        for _ in range(len(specs)):
            while True:
                try:
                    kind, payload = results.get(timeout=POLL_S)
                    break
                except queue.Empty:
                    if not any(p.is_alive() for p in procs):
                        codes = ", ".join(str(p.exitcode) for p in procs)
                        raise SimulationError(
                            f"every datagen worker process died (exit codes {codes}; out of memory, or a script "
                            "without `if __name__ == '__main__':`?); finished shards are kept: run again with --resume"
                        )
            if kind == "ok":
                yield payload
            elif kind == "input":
                raise InputError(payload)
            elif kind == "sim":
                raise SimulationError(payload)
            else:
                raise RuntimeError(f"a datagen worker failed:\n{payload}")
        for p in procs:
            p.join(timeout=10)
    finally:
        for p in procs:
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(timeout=5)
        tasks.close()
        results.close()


def _ray(cfg: DatagenConfig, specs: list[ShardSpec], opts: RunOptions) -> Iterator[ShardResult]:
    try:
        import ray
        from ray.util import ActorPool
    except ImportError:
        raise InputError("--engine ray needs Ray: pip install 'bayesgrasp[ray]'") from None
    started = False
    if not ray.is_initialized():
        kw = {"address": opts.address} if opts.address else {"num_cpus": opts.workers}
        try:
            ray.init(include_dashboard=False, log_to_driver=False, configure_logging=False, **kw)
        except (ConnectionError, ValueError, RuntimeError) as exc:
            raise InputError(f"cannot start or reach Ray at {opts.address or 'a new local instance'}: {exc}") from None
        started = True
    try:
        actor_cls = ray.remote(num_cpus=1)(ShardWorker)
        actors = [actor_cls.remote(cfg) for _ in range(min(opts.workers, len(specs)))]
        pool = ActorPool(actors)
        try:
            yield from pool.map_unordered(lambda a, s: a.run_shard.remote(s), specs)
        except ray.exceptions.RayTaskError as exc:
            cause = exc.cause if hasattr(exc, "cause") else None
            if isinstance(cause, BayesgraspError):
                raise cause from None
            raise
        finally:
            for a in actors:
                ray.kill(a)
    finally:
        if started:
            ray.shutdown()
