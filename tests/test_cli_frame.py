"""The ``bayesgrasp`` frame: one command registry, lazy imports, defaults in every --help,
Ctrl-C (exit 130, one line saying what was kept), OS errors while writing (one line naming
the path and the cause), outputs written whole, and MuJoCo's log kept out of the working folder.

The Ctrl-C and OS-error checks run real commands in a subprocess: a SIGINT to the command's
process group, as a terminal sends it, and a file-size limit (RLIMIT_FSIZE) standing for a
full disk (writes past it fail with EFBIG, even for root).
"""

from __future__ import annotations

import argparse
import os
import resource
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from queue import Queue

import pytest
from test_train_cli import write_synthetic_vpt

from bayesgrasp import cli
from bayesgrasp.core.options import ConfigOptions


def _default_sigint() -> None:
    """In the child: Ctrl-C as in a terminal. A shell runs background jobs with SIGINT
    ignored, and Python then leaves it ignored; CI may start the tests that way."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _bayesgrasp(*args: str, cwd: Path, **kw) -> subprocess.Popen:
    kw.setdefault("preexec_fn", _default_sigint)
    return subprocess.Popen(
        [sys.executable, "-m", "bayesgrasp", *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, so the SIGINT reaches the workers too
        **kw,
    )


# ------------------------------------------------------------------------------- the registry
def test_one_registry_names_every_command_once():
    names = [c.name for c in cli.COMMANDS]
    assert len(names) == len(set(names)) == 10
    import importlib

    for c in cli.COMMANDS:
        mod = importlib.import_module(c.module)
        assert callable(mod.configure) and mod.DESCRIPTION and mod.EPILOG, c.name


def test_top_level_help_lists_every_command_without_importing_torch():
    code = (
        "import sys, contextlib, io\n"
        "from bayesgrasp.cli import main, COMMANDS\n"
        "buf = io.StringIO()\n"
        "with contextlib.redirect_stdout(buf):\n"
        "    for argv in (['--help'], ['metric', '--help'], ['objects', 'list', '--help'], ['dataset', '--help']):\n"
        "        try:\n"
        "            main(argv)\n"
        "        except SystemExit:\n"
        "            pass\n"
        "text = buf.getvalue()\n"
        "assert all(c.name in text and c.help[:30] in text.replace(chr(10) + ' ' * 14, ' ') for c in COMMANDS), text\n"
        "print('torch' in sys.modules, 'cv2' in sys.modules)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["False", "False"]


def _subparsers(parser: argparse.ArgumentParser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield sub
                yield from _subparsers(sub)


def test_every_option_with_a_default_shows_it_in_help():
    parser = cli.build_parser()
    checked = 0
    for sub in _subparsers(parser):
        fmt = sub._get_formatter()
        for action in sub._actions:
            if not action.option_strings or action.help in (None, argparse.SUPPRESS):
                continue
            if isinstance(action, (argparse._HelpAction, argparse._StoreTrueAction, argparse._VersionAction)):
                continue
            text = fmt._get_help_string(action)
            if action.default is not None and action.default not in ([], ()):
                checked += 1
                assert "default" in text, f"{sub.prog} {action.option_strings}: {text}"
    assert checked >= 9
    # the config options (argparse default None: "keep the config's value") show the field's default
    import dataclasses

    from bayesgrasp.benchmarks.metric_consistency import ConsistencyConfig
    from bayesgrasp.benchmarks.policy_latency import LatencyConfig
    from bayesgrasp.benchmarks.table1 import Table1Config
    from bayesgrasp.datagen.config import DatagenConfig, RunOptions
    from bayesgrasp.learning.training import TrainConfig

    n = 0
    for cls in (TrainConfig, DatagenConfig, RunOptions, Table1Config, ConsistencyConfig, LatencyConfig):
        p = argparse.ArgumentParser()
        opts = ConfigOptions(cls)
        opts.add_to(p)
        fields = {f.name: f for f in dataclasses.fields(cls)}
        for o in opts.options:
            f = fields[o.name]
            if f.default is not dataclasses.MISSING and f.default is not None:
                action = next(a for a in p._actions if a.dest == o.dest)
                assert "default" in action.help, (cls.__name__, o.flag, action.help)
                n += 1
    assert n > 30


def test_help_shows_the_issue_s_missing_defaults_and_the_presets(capsys):
    for argv, pieces in (
        (["table1", "--help"], ["--attempts N", "(default: 50)", "(default: random)", "(default: 8)", "(default: 30)"]),
        (
            ["reproduce", "--help"],
            # the world the presets run in, not the package's default world
            [
                "{quick,tiny,paper}",
                "(default: quick)",
                "README gives the measured time",
                "(default: the preset's: paper)",
            ],
        ),
        (["train", "--help"], ["(paper: 165)", "(default: compact)", "--quick"]),
        (["datagen", "--help"], ["(default: 10)", "(default: local)", "--progress, --no-progress"]),
    ):
        with pytest.raises(SystemExit):
            cli.main(argv)
        out = " ".join(capsys.readouterr().out.split())  # as one line: the help wraps at the terminal width
        for piece in pieces:
            assert piece in out, (argv, piece)


def test_config_options_name_the_flag_in_errors():
    from bayesgrasp.benchmarks.table1 import Table1Config
    from bayesgrasp.core.errors import InputError

    opts = ConfigOptions(Table1Config)
    p = argparse.ArgumentParser()
    opts.add_to(p)
    cfg = opts.build(p.parse_args(["--attempts", "3", "--sets", "known", "--policies", "random,oracle"]))
    assert (cfg.attempts_per_object, cfg.sets, cfg.policies) == (3, ("known",), ("random", "oracle"))
    assert cfg.oracle_samples == Table1Config().oracle_samples  # not given: the config's default
    with pytest.raises(InputError, match=r"^--oracle-samples must be an integer >= 1, got 0$"):
        opts.build(p.parse_args(["--oracle-samples", "0"]))


# ------------------------------------------------------------------------------- MuJoCo's log
NAN_STEP = (
    "import numpy as np, bayesgrasp.sim, mujoco\n"
    "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><freejoint/><geom size=\".1\"/></body></worldbody></mujoco>')\n"
    "d = mujoco.MjData(m); d.qpos[0] = np.nan; mujoco.mj_step(m, d)\n"
    "print(int(d.warning[mujoco.mjtWarning.mjWARN_BADQPOS].number))\n"
)


def test_mujoco_log_never_lands_in_the_working_folder(tmp_path):
    proc = subprocess.run([sys.executable, "-c", NAN_STEP], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "1\n"  # the warning is counted (the cell reads it), not printed
    assert list(tmp_path.iterdir()) == []
    log = tmp_path / "logs" / "mujoco.txt"
    log.parent.mkdir()
    env = {**os.environ, "BAYESGRASP_MUJOCO_LOG": str(log)}
    proc = subprocess.run(
        [sys.executable, "-c", NAN_STEP], cwd=tmp_path, capture_output=True, text=True, timeout=120, env=env
    )
    assert proc.returncode == 0 and "Nan" in log.read_text() and not (tmp_path / "MUJOCO_LOG.TXT").exists()


# ------------------------------------------------------------------------------- Ctrl-C
def _wait_for(predicate, proc: subprocess.Popen, timeout_s: float) -> None:
    t0 = time.monotonic()
    while not predicate():
        if proc.poll() is not None:
            raise AssertionError(f"exited early ({proc.returncode}): {proc.communicate()}")
        if time.monotonic() - t0 > timeout_s:
            proc.kill()
            raise AssertionError("timed out waiting")
        time.sleep(0.2)


def _alive_in_group(pid: int) -> list[str]:
    """The processes of process group ``pid`` still running (zombies left out: multiprocessing's
    tracker may be one), as ``ps`` lists them."""
    group = subprocess.run(["ps", "-o", "stat=,args=", "-g", str(pid)], capture_output=True, text=True).stdout
    return [line for line in group.splitlines() if line.strip() and not line.strip().startswith("Z")]


def _interrupt(proc: subprocess.Popen, group: bool = True, sig: int = signal.SIGINT) -> tuple[int, str, str]:
    """Send ``sig`` to the child's process group (Ctrl-C in a terminal) or, ``group`` False, to
    the child alone (``kill PID``); its exit status and output."""
    if group:
        os.killpg(proc.pid, sig)
    else:
        os.kill(proc.pid, sig)
    try:
        out, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise
    return proc.returncode, out, err


CTRL_C_BOUND_S = 5.0
"""The longest an interrupted multi-worker datagen may take to exit in the test [s]: a hang check
(the workers used to finish their shard: 10.7 s); the measured figure (0.5 s) is in the README."""


MARK = "test: the known point is reached"
"""The line a child started by ``_bayesgrasp_at`` writes to stderr at the point the test names."""

AT_POINT = """
import sys, time
import {module} as mod
from bayesgrasp.cli import main

real = getattr(mod, {name!r})
reached = []


def at_point(*args, **kw):
    out = real(*args, **kw)
    if not reached:
        reached.append(True)
        print({mark!r}, file=sys.stderr, flush=True)
        while {hold}:  # the run waits here until the signal, so it cannot end before it
            time.sleep(0.05)
    return out


setattr(mod, {name!r}, at_point)
sys.exit(main(sys.argv[1:]))
"""


def _bayesgrasp_at(module: str, name: str, hold: bool, *args: str, cwd: Path) -> tuple[subprocess.Popen, list[str]]:
    """``bayesgrasp ARGS`` in a child that writes ``MARK`` to stderr once ``module.name`` has first
    returned (and, with ``hold``, waits there): the test signals at that known point, never on a
    timer. Returns once the mark is read, with the stderr lines before it."""
    code = AT_POINT.format(module=module, name=name, mark=MARK, hold=hold)
    proc = subprocess.Popen(
        [sys.executable, "-c", code, *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, so the SIGINT reaches the workers too
        preexec_fn=_default_sigint,
    )
    lines: list[str] = []
    # stderr is read by a thread up to the mark, so that a child that never reaches the point (a
    # hook on a name the code no longer calls) fails the test at the timeout instead of blocking
    # it in readline
    queue: Queue[str] = Queue()

    def pump() -> None:
        for line in iter(proc.stderr.readline, ""):
            queue.put(line)
            if line == MARK + "\n":
                return

    threading.Thread(target=pump, daemon=True).start()

    def marked() -> bool:
        while not queue.empty():
            lines.append(queue.get())
            if lines[-1] == MARK + "\n":
                return True
        return False

    _wait_for(marked, proc, 300)
    return proc, lines[:-1]


def test_ctrl_c_in_datagen_stops_the_workers_keeps_the_shards_and_resumes_to_the_same_file(tmp_path):
    args = ["datagen", "--objects", "screw", "--grasps-per-object", "24", "--grasps-per-scene", "2"]
    args += ["--scenes-per-shard", "1", "--workers", "2", "--no-progress", "--out", "d.h5"]
    (tmp_path / "run").mkdir()
    # A known point, not a race: the parent holds once the first shard is on disk (12 shards in
    # all), so the run is still going when the SIGINT comes; its workers are mid-shard.
    proc, _ = _bayesgrasp_at("bayesgrasp.datagen.shards", "write_shard", True, *args, cwd=tmp_path / "run")
    shards = tmp_path / "run" / "d.h5.shards"
    n_kept = len(list(shards.glob("shard_*.h5")))
    assert 1 <= n_kept < 12
    os.killpg(proc.pid, signal.SIGINT)
    t0 = time.monotonic()
    try:
        _, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise
    took_s = time.monotonic() - t0
    assert proc.returncode == 130, err
    assert took_s < CTRL_C_BOUND_S, f"Ctrl-C took {took_s:.1f} s to stop the run"
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert err.startswith("bayesgrasp datagen: interrupted; ") and "kept in d.h5.shards" in err
    assert "run the same command with --resume" in err
    assert not (tmp_path / "run" / "d.h5").exists()
    time.sleep(0.5)
    alive = _alive_in_group(proc.pid)
    assert not alive, f"processes of the run outlived it: {alive}"  # (multiprocessing's tracker may be a zombie)
    done = subprocess.run(
        [sys.executable, "-m", "bayesgrasp", *args, "--resume"], cwd=tmp_path / "run", capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "run" / "d.h5").is_file() and not shards.exists()
    (tmp_path / "whole").mkdir()
    whole = subprocess.run(
        [sys.executable, "-m", "bayesgrasp", *args], cwd=tmp_path / "whole", capture_output=True, text=True
    )
    assert whole.returncode == 0, whole.stderr
    assert (tmp_path / "run" / "d.h5").read_bytes() == (tmp_path / "whole" / "d.h5").read_bytes()


def test_sigterm_to_datagen_stops_its_workers_and_keeps_the_shards(tmp_path):
    """``kill PID`` (a scheduler ending a job) reaches the parent only: it must stop its workers
    itself, as on Ctrl-C, instead of dying and leaving them computing."""
    args = ["datagen", "--objects", "screw", "--grasps-per-object", "24", "--grasps-per-scene", "2"]
    args += ["--scenes-per-shard", "1", "--workers", "2", "--no-progress", "--out", "d.h5"]
    proc, _ = _bayesgrasp_at("bayesgrasp.datagen.shards", "write_shard", True, *args, cwd=tmp_path)
    rc, _, err = _interrupt(proc, group=False, sig=signal.SIGTERM)
    assert rc == 143, err
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert err.startswith("bayesgrasp datagen: terminated; ") and "kept in d.h5.shards" in err
    time.sleep(0.5)
    alive = _alive_in_group(proc.pid)
    assert not alive, f"processes of the run outlived it: {alive}"


def _semaphores() -> set[str]:
    """The named POSIX semaphores multiprocessing has made on this machine (``/dev/shm/sem.mp-*``)."""
    return {f.name for f in Path("/dev/shm").glob("sem.mp-*")}


def test_sigterm_to_table1_stops_the_process_of_its_other_set(tmp_path):
    """``table1 --processes 2`` runs the novel set in a spawned process: ``kill PID`` reaches the
    parent alone, which must end that process too, write nothing and leave nothing behind. The
    signal is sent once that process is inside its set (its progress lock, a named semaphore,
    exists): killed outright there, it would leave the semaphore for the resource tracker to
    report on the terminal."""
    before = _semaphores()
    args = ["table1", "--policies", "heuristic", "--attempts", "3", "--processes", "2", "--no-progress"]
    proc, _ = _bayesgrasp_at(
        "bayesgrasp.benchmarks.table1.runner", "scene_attempts", True, *args, "--out", "t1", cwd=tmp_path
    )
    at_mark = _semaphores()
    _wait_for(lambda: bool(_semaphores() - at_mark), proc, 120)
    rc, _, err = _interrupt(proc, group=False, sig=signal.SIGTERM)
    assert rc == 143, err
    assert (
        err
        == "bayesgrasp table1: terminated; nothing was written to t1 (a Table I run does not resume); run the command again\n"
    )
    time.sleep(0.5)
    alive = _alive_in_group(proc.pid)
    assert not alive, f"processes of the run outlived it: {alive}"
    assert not (tmp_path / "t1").exists()
    assert not _semaphores() - before, "the run left named semaphores behind"


def test_ctrl_c_in_train_writes_nothing(tmp_path):
    write_synthetic_vpt(tmp_path / "vpt.h5", n_scenes=4, grasps_per_scene=8)
    args = ["train", "--data", "vpt.h5", "--model", "scg", "--quick", "--epochs", "5000", "--patience", "0"]
    args += ["--no-progress"]  # no early stopping: it trains until interrupted
    # the known point: the first epoch's figures are computed (training is under way; 5000 epochs
    # cannot end before the signal)
    proc, lines = _bayesgrasp_at(
        "bayesgrasp.learning.fitting", "classification_figures", False, *args, "--out", "runs/scg", cwd=tmp_path
    )
    (estimate,) = [line for line in lines if line.startswith("estimate:")]
    assert "5000 epochs x " in estimate and " min on CPU (2 cores)" in estimate
    rc, _, err = _interrupt(proc)
    assert rc == 130, err
    assert (
        err
        == "bayesgrasp train: interrupted; nothing was written to runs/scg (a training does not resume); run the command again\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["vpt.h5"]  # no runs/, no temporary folder


# ------------------------------------------------------------------------------- OS errors
def _file_size_limit(n_bytes: int):
    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (n_bytes, n_bytes))

    return limit


def test_a_full_disk_during_datagen_is_one_line_and_the_finished_shards_stay(tmp_path):
    args = ["datagen", "--objects", "screw", "--grasps-per-object", "2", "--grasps-per-scene", "2"]
    args += ["--workers", "1", "--no-progress", "--out", "d.h5"]
    proc = _bayesgrasp(*args, cwd=tmp_path, preexec_fn=_file_size_limit(20_000))  # SIGINT not needed
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 1, err
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert err.startswith("bayesgrasp datagen: error: d.h5.shards/shard_00000.h5.tmp: File too large"), err
    assert err.endswith("the finished shards are kept: run the same command with --resume\n")
    assert sorted(p.name for p in (tmp_path / "d.h5.shards").iterdir()) == ["config.json"]  # no partial shard
    assert not (tmp_path / "d.h5").exists()


def test_outputs_are_written_whole_into_an_existing_folder(tmp_path):
    from bayesgrasp.core.outputs import staged_dir

    final = tmp_path / "out"
    final.mkdir()
    (final / "mine.txt").write_text("kept")
    (final / "a.txt").write_text("old")
    with staged_dir(final) as tmp:
        (tmp / "a.txt").write_text("new")
        (tmp / "sub").mkdir()
        (tmp / "sub" / "b.txt").write_text("b")
        assert not (final / "sub").exists()  # nothing under the final name until done
    assert sorted(p.name for p in final.iterdir()) == ["a.txt", "mine.txt", "sub"]
    assert (final / "a.txt").read_text() == "new" and (final / "mine.txt").read_text() == "kept"
    with pytest.raises(KeyboardInterrupt), staged_dir(tmp_path / "never") as tmp:
        (tmp / "half.txt").write_text("half")
        raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


# ------------------------------------------------------------------------------- configs
@pytest.mark.parametrize(
    "make",
    [
        lambda: __import__("bayesgrasp.sim.protocol", fromlist=["x"]).ProtocolConfig(pregrasp_s=-1.0),
        lambda: __import__("bayesgrasp.sim.protocol", fromlist=["x"]).ProtocolConfig(shake_cycles=0),
        lambda: __import__("bayesgrasp.sim.tactile", fromlist=["x"]).TactileConfig(counts_per_n=0.0),
        lambda: __import__("bayesgrasp.sim.tactile", fromlist=["x"]).TactileConfig(side="middle"),
        lambda: __import__("bayesgrasp.sim.ur5", fromlist=["x"]).UR5Config(kp_big=-1.0),
        lambda: __import__("bayesgrasp.sim.scene", fromlist=["x"]).PhysicsConfig(timestep_s=1.0),
        lambda: __import__("bayesgrasp.sim.gripper", fromlist=["x"]).GripperConfig(pad_width_m=0.0),
    ],
)
def test_sim_configs_raise_the_project_s_input_error(make):
    from bayesgrasp.core.errors import InputError

    with pytest.raises(InputError):
        make()
