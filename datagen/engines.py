"""Engines: who computes the shards. Each yields ``ShardResult``s as they finish (any order);
the caller writes them. A shard's content never depends on the engine, the worker count or
the threads per worker.

- ``inline``: this process, one ``ShardWorker`` (``workers == 1`` with the local engine);
- ``local``: this process and a persistent pool of ``workers - 1`` more processes
  (multiprocessing "spawn": a fresh interpreter, nothing inherited), started when the engine
  opens and kept until it closes. Each builds its ``ShardWorker`` (compiled cells, renderer)
  once per config; a collector thread gives each spawned worker its next shard spec the
  moment it reports ready or sends a result (one shard at a time), and this process computes
  the next unqueued shard itself whenever no result is waiting. It starts at once, while the
  others import and compile (about 1.5-1.8 s on a 2-core machine), so 2 workers beat 1 even
  on a few dozen trials; starting processes is paid once per engine, not per run:
  ``generate(..., engine=...)`` can reuse one engine for many datasets;
- ``ray``: ``workers`` Ray actors, each a ``ShardWorker``, on a local Ray instance or the
  cluster at ``address``. Results travel back through Ray's object store, so the workers need
  the ``bayesgrasp`` package installed but no shared file system.

Every worker steps its batches with ``RunOptions.threads`` threads (``mujoco.batch.Batch``).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import threading
import traceback
from collections.abc import Iterator

from bayesgrasp.core.errors import BayesgraspError, InputError, SimulationError
from bayesgrasp.datagen.config import DatagenConfig, RunOptions
from bayesgrasp.datagen.plan import ShardSpec
from bayesgrasp.datagen.worker import ShardResult, ShardWorker

POLL_S = 1.0
"""How often an idle local worker checks that its parent is still alive, and the parent that
its workers are [s]."""

COLLECT_POLL_S = 0.05
"""How long the parent's collector thread waits for a message before checking whether its run
has ended [s]: the longest a finished run waits for the thread to stop."""

COLLECT_JOIN_S = 2.0
"""The longest a run waits for its collector thread to stop [s]."""

CLOSE_JOIN_S = 10.0
"""How long a normal close waits for each idle worker to exit before terminating it [s]."""

KILL_JOIN_S = 5.0
"""How long a close waits for a terminated (then a killed) worker to end [s]."""


def threads_per_worker(opts: RunOptions) -> int:
    """Simulation threads of each worker: ``opts.threads``, or (0) this machine's CPUs shared
    out among the workers, at least 1."""
    if opts.threads:
        return opts.threads
    return max(1, (os.cpu_count() or 1) // opts.workers)


class Engine:
    """A connected engine: ``map(specs, cfg)`` yields results as they finish; ``close()`` frees it.

    Opening it (``open_engine``) does everything that can fail for a reason the user can fix
    (Ray missing or unreachable) before the caller writes any file, and starts the local
    pool's processes (they build ``cfg``'s cells while the caller prepares)."""

    def __init__(self, cfg: DatagenConfig, opts: RunOptions) -> None:
        self.cfg, self.opts = cfg, opts
        self.nthread = threads_per_worker(opts)
        self._ray_started = False
        self._inline: ShardWorker | None = None
        self._pool: _Pool | None = None
        if opts.engine == "ray":
            self._ray_started = _ray_connect(opts)
        elif opts.workers > 1:
            self._pool = _Pool(opts.workers - 1, cfg, self.nthread)  # and this process

    def map(self, specs: list[ShardSpec], cfg: DatagenConfig | None = None) -> Iterator[ShardResult]:
        """Compute ``specs`` of ``cfg`` (default: the config the engine was opened with)."""
        cfg = self.cfg if cfg is None else cfg
        if not specs:
            return iter(())
        if self.opts.engine == "ray":
            return _ray(cfg, specs, self.opts, self.nthread)
        if self._pool is None:
            return self._map_inline(cfg, specs)
        return self._pool.map(cfg, specs, self._inline_worker(cfg))

    def _inline_worker(self, cfg: DatagenConfig) -> ShardWorker:
        if self._inline is None or self._inline.cfg != cfg:
            self._inline = None  # one config at a time: free the cells of the last one first
            self._inline = ShardWorker(cfg, nthread=self.nthread)
        return self._inline

    def _map_inline(self, cfg: DatagenConfig, specs: list[ShardSpec]) -> Iterator[ShardResult]:
        worker = self._inline_worker(cfg)
        for spec in specs:
            yield worker.run_shard(spec)

    def wait_ready(self) -> None:
        """Block until the engine's workers are started and warm (cells compiled, renderers
        open) for its config; Ray actors start on their first shard."""
        if self.opts.engine != "ray":
            self._inline_worker(self.cfg).warm()
        if self._pool is not None:
            self._pool.wait_ready(self.cfg)

    def close(self, abort: bool = False) -> None:
        """Free the engine. ``abort`` (an interrupted or failed run): stop the worker processes at
        once instead of letting them finish their shard (issue 27: Ctrl-C took 10.7 s); a shard in
        progress is lost, as a killed run's, and ``--resume`` computes it again."""
        if self._pool is not None:
            self._pool.close(abort=abort)
            self._pool = None
        if self._ray_started:
            import ray

            ray.shutdown()
            self._ray_started = False

    def __enter__(self) -> Engine:
        return self

    def __exit__(self, exc_type, *exc) -> None:
        self.close(abort=exc_type is not None)


def open_engine(cfg: DatagenConfig, opts: RunOptions) -> Engine:
    """The engine of ``opts``, connected (see ``Engine``)."""
    return Engine(cfg, opts)


def run_shards(cfg: DatagenConfig, specs: list[ShardSpec], opts: RunOptions) -> Iterator[ShardResult]:
    """Compute ``specs`` with the engine of ``opts``; yields results as they finish."""
    with open_engine(cfg, opts) as engine:
        yield from engine.map(specs)


def _pool_worker(wid: int, tasks, results, nthread: int) -> None:
    """Body of pool process ``wid``: ("config", key, cfg) builds the worker of a config (and
    warms its cells), ("run", run, spec) computes a shard; results go back as (kind, wid, tag,
    payload), an error as its kind and message, after which the process ends.

    Ctrl-C is left to the parent, which stops the workers itself."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    worker: ShardWorker | None = None
    parent = mp.parent_process()
    while True:
        try:
            msg = tasks.get(timeout=POLL_S)
        except queue.Empty:
            if parent is not None and not parent.is_alive():
                return
            continue
        if msg is None:
            return
        kind, tag, payload = msg
        try:
            if kind == "config":
                worker = None  # one config at a time: free the cells of the last one first
                worker = ShardWorker(payload, nthread=nthread)
                worker.warm()
                results.put(("ready", wid, tag, None))
            else:
                results.put(("ok", wid, tag, worker.run_shard(payload)))
        except Exception as exc:  # sent to the parent, which raises it
            what = f"shard {payload.index}" if kind == "run" else "warm-up"
            err = "input" if isinstance(exc, InputError) else "sim" if isinstance(exc, BayesgraspError) else "bug"
            results.put((err, wid, tag, f"{what}: {exc}" if err != "bug" else traceback.format_exc()))
            return


class _Pool:
    """``n`` spawned worker processes, each with its own task queue, sharing one result queue.

    Each ``map`` call is a run with its own tag; results of an abandoned run (its consumer
    stopped early) are dropped when they arrive."""

    def __init__(self, n: int, cfg: DatagenConfig, nthread: int) -> None:
        ctx = mp.get_context("spawn")
        self.results = ctx.Queue()
        self.tasks = [ctx.Queue() for _ in range(n)]
        self.procs = [
            ctx.Process(target=_pool_worker, args=(i, q, self.results, nthread), daemon=True)
            for i, q in enumerate(self.tasks)
        ]
        import signal

        # Started with SIGINT ignored, the workers' interpreters keep ignoring it from their first
        # instruction on (a Ctrl-C while they import would print their tracebacks); the parent
        # handles Ctrl-C and stops them.
        main_thread = threading.current_thread() is threading.main_thread()
        handler = signal.signal(signal.SIGINT, signal.SIG_IGN) if main_thread else None
        try:
            for p in self.procs:
                p.start()
        finally:
            if handler is not None:
                signal.signal(signal.SIGINT, handler)
        self.configs = [""] * n  # the config each worker was sent
        self.ready: set[tuple[int, str]] = set()
        self.outstanding = [0] * n
        self.failed: dict[int, str] = {}  # worker -> the error it sent (it has stopped since)
        self.runs = 0
        self._collector: tuple[threading.Event, threading.Thread] | None = None  # the current run's
        self._send_config(cfg)

    def _send_config(self, cfg: DatagenConfig) -> str:
        key = cfg.digest()
        for i, q in enumerate(self.tasks):
            if self.configs[i] != key:
                q.put(("config", key, cfg))
                self.configs[i] = key
                self.ready.discard((i, key))  # it rebuilds: ready again only when it says so
        return key

    def _error(self, kind: str, payload: str) -> Exception:
        """The exception a worker's error message of ``kind`` stands for."""
        if kind == "input":
            return InputError(payload)
        if kind == "sim":
            return SimulationError(payload)
        return RuntimeError(f"a datagen worker failed:\n{payload}")

    def _dead_worker(self) -> Exception | None:
        """A SimulationError naming the first worker process that has stopped, if any has."""
        for i, p in enumerate(self.procs):
            if p.is_alive():
                continue
            if i in self.failed:
                return SimulationError(
                    f"datagen worker process {i + 1} stopped after an error in an earlier run "
                    f"({self.failed[i].splitlines()[-1]}); open a new engine"
                )
            return SimulationError(
                f"datagen worker process {i + 1} died (exit code {p.exitcode}; out of memory, or a script "
                "without `if __name__ == '__main__':`?); finished shards are kept: run again with --resume"
            )
        return None

    def _record(self, kind: str, wid: int, tag: str, payload) -> None:
        """Book a worker's message: ready for a config, a result in (its slot free again), or
        the error after which it stopped."""
        if kind == "ready":
            self.ready.add((wid, tag))
        elif kind == "ok":
            self.outstanding[wid] -= 1
        else:
            self.failed[wid] = payload

    def _stop_collector(self) -> None:
        """Stop the collector of the last run, if it still runs (its consumer never closed it)."""
        if self._collector is not None:
            stop, thread = self._collector
            stop.set()
            thread.join(timeout=COLLECT_JOIN_S)
            self._collector = None

    def wait_ready(self, cfg: DatagenConfig) -> None:
        """Block until every worker has built (and warmed) the worker of ``cfg``."""
        self._stop_collector()
        key = self._send_config(cfg)
        while not all((i, key) in self.ready for i in range(len(self.tasks))):
            try:
                kind, wid, tag, payload = self.results.get(timeout=POLL_S)
            except queue.Empty:
                dead = self._dead_worker()
                if dead is not None:
                    raise dead from None
                continue
            self._record(kind, wid, tag, payload)  # an "ok" here is a result of an abandoned run
            if kind not in ("ready", "ok"):
                raise SimulationError(f"a datagen worker failed while starting: {payload}")

    def map(self, cfg: DatagenConfig, specs: list[ShardSpec], inline: ShardWorker) -> Iterator[ShardResult]:
        """Compute ``specs`` on the pool and in this process too (``inline``, its worker).

        A collector thread takes the pool's messages as they come and gives a worker its next
        shard at once (when it reports ready for this config, and after each result), so a
        spawned worker never waits for this process to finish a shard of its own. This process
        takes the next unqueued shard itself whenever no result is waiting, and checks every
        ``POLL_S`` that the workers live. Each spawned worker has one shard at a
        time: a second one queued behind it could be left waiting at the end of a run while this
        process sits idle (measured: 4 shards on 2 workers took 3 shard times instead of 2).
        A new run (or ``wait_ready``) stops the collector of the last one: resuming an older
        run's iterator after that raises."""
        self._stop_collector()
        key = self._send_config(cfg)
        self.runs += 1
        run = f"run{self.runs}"
        todo = list(reversed(specs))
        lock = threading.Lock()  # todo, outstanding, ready and stop: shared with the collector
        got: queue.Queue = queue.Queue()  # ("ok", result) or ("error", exception) for this thread
        stop = threading.Event()

        def feed(i: int) -> None:  # with the lock held
            if stop.is_set() or (i, key) not in self.ready:
                return
            if todo and self.outstanding[i] == 0:  # one shard at a time (docstring)
                self.tasks[i].put(("run", run, todo.pop()))
                self.outstanding[i] += 1

        def collect() -> None:
            try:
                while not stop.is_set():
                    try:
                        kind, wid, tag, payload = self.results.get(timeout=COLLECT_POLL_S)
                    except queue.Empty:
                        continue
                    with lock:
                        self._record(kind, wid, tag, payload)
                        if kind not in ("ready", "ok"):  # the worker has stopped: this run fails if
                            if tag in (run, key):  # it was a shard of this run, or building this config
                                got.put(("error", self._error(kind, payload)))
                            continue
                        feed(wid)
                    if kind == "ok" and tag == run:  # results of an abandoned run are dropped
                        got.put(("ok", payload))
            except BaseException as exc:  # pragma: no cover - a bug here must not hang the run
                got.put(("error", exc))

        collector = threading.Thread(target=collect, name="datagen-collector", daemon=True)
        self._collector = (stop, collector)
        with lock:
            for i in range(len(self.tasks)):
                feed(i)
        collector.start()
        done, dead_seen = 0, False
        try:
            while done < len(specs):
                if stop.is_set():  # only a newer run sets it before this loop ends
                    raise RuntimeError(f"datagen {run} was superseded by a newer run on its engine")
                try:
                    kind, payload = got.get_nowait()
                except queue.Empty:
                    with lock:
                        spec = todo.pop() if todo else None
                    if spec is not None:  # nothing from the pool yet: compute a shard here
                        done += 1
                        yield inline.run_shard(spec)
                        continue
                    try:
                        kind, payload = got.get(timeout=POLL_S)
                    except queue.Empty:
                        if stop.is_set():
                            continue  # superseded: said at the top of the loop
                        if not collector.is_alive():  # pragma: no cover - it forwards its own failures
                            raise RuntimeError("the datagen result collector stopped") from None
                        # A dead worker is reported at the second check in a row: time for the
                        # collector to forward the error a worker sent before it stopped.
                        dead = self._dead_worker()
                        if dead is not None and dead_seen:
                            raise dead from None
                        dead_seen = dead is not None
                        continue
                if kind == "error":
                    raise payload
                done += 1
                yield payload
        finally:
            with lock:
                stop.set()
            # Bounded: a collector stuck reading a message a killed worker never finished writing
            # is a daemon thread, left behind.
            collector.join(timeout=COLLECT_JOIN_S)
            if self._collector is not None and self._collector[1] is collector:
                self._collector = None

    def close(self, abort: bool = False) -> None:
        """Stop the workers: ask them to exit after their current task (``abort`` False: up to
        ``CLOSE_JOIN_S`` each, then terminated), or terminate them at once (``abort``: Ctrl-C or an
        error; SIGTERM ends a worker inside MuJoCo too, it has no handler for it)."""
        self._stop_collector()
        if not abort:
            for q in self.tasks:
                q.put(None)
            for p in self.procs:
                p.join(timeout=CLOSE_JOIN_S)
        for p in self.procs:
            if p.is_alive():
                p.terminate()
        for p in self.procs:
            p.join(timeout=KILL_JOIN_S)
            if p.is_alive():  # pragma: no cover - SIGTERM is not handled in the workers
                p.kill()
                p.join(timeout=KILL_JOIN_S)
        for q in (*self.tasks, self.results):
            if abort:  # what is still queued for a terminated worker must not hold up this process's exit
                q.cancel_join_thread()
            q.close()


RAY_PROBE_TIMEOUT_S = 5.0
"""How long to wait for a TCP connection to a ``host:port`` Ray address before refusing it [s]."""


def _probe(address: str) -> None:
    """InputError when ``host:port`` (or ``ray://host:port``) accepts no TCP connection."""
    import socket

    target = address.split("://", 1)[-1]
    host, sep, port = target.rpartition(":")
    if not sep or not port.isdigit():
        return  # "auto" and the like: Ray resolves them
    try:
        socket.create_connection((host, int(port)), timeout=RAY_PROBE_TIMEOUT_S).close()
    except OSError as exc:
        raise InputError(f"cannot reach the Ray cluster at --address {address}: {exc.strerror or exc}") from None


def _ray_connect(opts: RunOptions) -> bool:
    """Start or join Ray; True when this call started it (and must shut it down)."""
    try:
        import ray
    except ImportError:
        raise InputError("--engine ray needs Ray: pip install 'bayesgrasp[ray]'") from None
    if ray.is_initialized():
        return False
    if opts.address:
        _probe(opts.address)
    kw = {"address": opts.address} if opts.address else {"num_cpus": opts.workers}
    try:
        ray.init(include_dashboard=False, log_to_driver=False, **kw)
    except (ConnectionError, ValueError, RuntimeError) as exc:
        where = f"the Ray cluster at --address {opts.address}" if opts.address else "a local Ray instance"
        raise InputError(f"cannot start or reach {where}: {str(exc).splitlines()[0]}") from None
    return True


def _ray(cfg: DatagenConfig, specs: list[ShardSpec], opts: RunOptions, nthread: int) -> Iterator[ShardResult]:
    import ray
    from ray.util import ActorPool

    actor_cls = ray.remote(num_cpus=1)(ShardWorker)
    actors = [actor_cls.remote(cfg, nthread=nthread) for _ in range(min(opts.workers, len(specs)))]
    pool = ActorPool(actors)
    try:
        yield from pool.map_unordered(lambda a, s: a.run_shard.remote(s), specs)
    except ray.exceptions.RayTaskError as exc:
        cause = getattr(exc, "cause", None)
        if isinstance(cause, BayesgraspError):
            raise cause from None
        raise
    finally:
        for a in actors:
            ray.kill(a)
