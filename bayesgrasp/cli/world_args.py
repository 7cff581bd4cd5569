"""``--world NAME``: the one option that picks a named world (``bayesgrasp.sim.worlds``) in every
command that simulates."""

from __future__ import annotations

import argparse


def add_world_arg(p: argparse.ArgumentParser, default: str | None = None, shown: str | None = None) -> None:
    """Add ``--world NAME`` (choices and their one-line summaries in the help). ``shown``: what
    the help calls the default, where the command's default is not the package's (``reproduce``:
    its preset's world)."""
    from bayesgrasp.sim.worlds import DEFAULT_WORLD, WORLD_NAMES, worlds_help

    shown = shown or default or DEFAULT_WORLD
    p.add_argument(
        "--world",
        choices=WORLD_NAMES,
        default=default,
        metavar="NAME",
        help=f"the simulated world (default: {shown}): {worlds_help()}",
    )


def world_name(args: argparse.Namespace) -> str:
    """The world the arguments ask for (the default when not given)."""
    from bayesgrasp.sim.worlds import DEFAULT_WORLD

    return args.world or DEFAULT_WORLD
