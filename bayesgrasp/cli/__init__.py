"""The ``bayesgrasp`` command: one subcommand per module of this package.

Each module in ``COMMAND_MODULES`` defines ``register(subparsers)``, which adds its parser
and sets ``func`` (called with the parsed arguments, returning an exit status). Errors the
user can fix (``sim.errors.InputError``) are printed as one line and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from sim.errors import BayesgraspError, InputError

COMMAND_MODULES = (
    "bayesgrasp.cli.trial",
    "bayesgrasp.cli.metric",
)

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, as argparse does, but shorter
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser, with every registered subcommand."""
    parser = _Parser(
        prog="bayesgrasp",
        description="Simulated Bayesian Grasp: grasp trials with tactile readings, "
        "datasets, training and the Table I benchmark.",
    )
    from bayesgrasp import __version__

    parser.add_argument("--version", action="version", version=f"bayesgrasp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"bayesgrasp {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except BayesgraspError as exc:
        print(f"bayesgrasp {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
