"""The ``bayesgrasp`` command: one subcommand per entry of ``COMMANDS``.

``COMMANDS`` is the one registry: each entry names the subcommand, the module that implements
it and its one-line help. The module defines ``DESCRIPTION``, ``EPILOG`` and
``configure(parser)``, which adds the options and sets ``func`` (called with the parsed
arguments, returning an exit status); optionally ``interrupted(args) -> str``, the line
printed after Ctrl-C saying what was kept and how to go on. Only the module of the command
being run is imported, so ``bayesgrasp --help`` and the light commands never import PyTorch.

Exit statuses, the same for every command: 0 done; 1 the work failed (an unstable
simulation, a worker that died, an OS error while writing: the line names the path and the
cause); 2 bad input (``bayesgrasp.core.errors.InputError``: one line naming the value and what
is allowed, printed before any long work); 130 interrupted with Ctrl-C.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from dataclasses import dataclass

from bayesgrasp.core.options import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_USAGE, Parser, run_guarded

__all__ = ["COMMANDS", "EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_USAGE", "Command", "build_parser", "main"]


@dataclass(frozen=True)
class Command:
    """A subcommand: its name, the module implementing it and its one-line help."""

    name: str
    module: str
    help: str


COMMANDS = (
    Command("trial", "bayesgrasp.cli.trial", "run one grasp trial and print the tactile image, truth and score"),
    Command(
        "objects", "bayesgrasp.cli.objects", "list the object library, or render one object with its collision hulls"
    ),
    Command("metric", "bayesgrasp.cli.metric", "score tactile images with eq. 1 (JSON, NPY or HDF5 dataset input)"),
    Command("datagen", "bayesgrasp.cli.datagen", "make a VPT dataset (HDF5) of simulated, labelled grasp trials"),
    Command(
        "dataset", "bayesgrasp.cli.dataset", "inspect a VPT dataset file (counts, score histogram, COM signal check)"
    ),
    Command(
        "pretrain",
        "bayesgrasp.cli.pretrain",
        "self-supervised pretraining of the SCG / vision backbone (RGB patch -> height map, no labels)",
    ),
    Command("train", "bayesgrasp.cli.train", "train the GRE, SCG or vision-baseline classifier on a VPT file"),
    Command(
        "eval", "bayesgrasp.cli.eval", "known-object and leave-one-object-out accuracy beside the paper's (Sec. V.B)"
    ),
    Command("table1", "bayesgrasp.cli.table1", "rerun Table I in simulation (success per object and policy)"),
    Command("reproduce", "bayesgrasp.cli.reproduce", "run every experiment of the paper and write report.md"),
)

COMMON_EXIT = """\
every command: exit status 1 also when writing fails (the line names the path and the cause:
no space left, read-only file system, ...); 130 when interrupted with Ctrl-C (the line says
what was kept and how to go on). Outputs are checked before any work, written under
temporary names and renamed when complete."""


def command(name: str) -> Command | None:
    """The registry entry of subcommand ``name`` (None when there is none)."""
    return next((c for c in COMMANDS if c.name == name), None)


def add_command(sub, cmd: Command) -> argparse.ArgumentParser:
    """Import ``cmd``'s module and add its full parser to the subparsers ``sub``."""
    mod = importlib.import_module(cmd.module)
    epilog = (getattr(mod, "EPILOG", "") + "\n\n" + COMMON_EXIT).strip()
    p = sub.add_parser(cmd.name, help=cmd.help, description=getattr(mod, "DESCRIPTION", cmd.help), epilog=epilog)
    mod.configure(p)
    p.set_defaults(_interrupted=getattr(mod, "interrupted", None))
    return p


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser. With ``argv``, only the subcommand it names is imported and fully
    configured (the others get their one-line help); without, every subcommand is."""
    parser = Parser(
        prog="bayesgrasp",
        description="Simulated Bayesian Grasp: grasp trials with tactile readings, "
        "datasets, training and the Table I benchmark.",
        epilog=COMMON_EXIT,
    )
    from bayesgrasp import __version__

    parser.add_argument("--version", action="version", version=f"bayesgrasp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    chosen = None
    if argv is not None:
        chosen = next((a for a in argv if not a.startswith("-")), None)
        if command(chosen) is None:
            chosen = ""  # no subcommand (or a wrong one): list them all, import none
    for cmd in COMMANDS:
        if chosen is None or cmd.name == chosen:
            add_command(sub, cmd)
        else:
            sub.add_parser(cmd.name, help=cmd.help)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    state = argparse.Namespace(command=None, _interrupted=None)

    def body() -> int:
        nonlocal state
        state = build_parser(argv).parse_args(argv)
        return state.func(state)

    def prog() -> str:
        return f"bayesgrasp {state.command}" if state.command else "bayesgrasp"

    def interrupted() -> str | None:
        hook = getattr(state, "_interrupted", None)
        return hook(state) if hook is not None else None

    return run_guarded(prog, body, interrupted)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
