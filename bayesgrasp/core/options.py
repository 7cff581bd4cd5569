"""Command-line options declared on the config dataclasses: one mechanism for every command.

A config field becomes an option when it is declared with ``option(default, help, ...)``
(a ``dataclasses.field`` whose metadata holds the help text and, when it is not
``--<field-name>``, the flag). ``ConfigOptions(cls)`` adds one argparse option per such
field and builds the config from the parsed arguments; the config's own ``__post_init__``
validates the values, and its error messages are rewritten to name the flag the user typed
(``TrainConfig.epochs must be ...`` -> ``--epochs must be ...``). So the config stays the one
place that defines a setting's name, type, default, bounds and help; no command copies a
field by hand.

Why our own ~150 lines and not a typed-CLI library (tyro, simple-parsing): the commands share
one argparse tree with lazily imported subcommands (``bayesgrasp --help`` must not import
PyTorch), every error is one line with exit status 2, and several flags are not config fields
(input and output paths, ``--resume``, ``--json``). tyro builds its own parser per config,
prints multi-line, coloured error panels and reads help from docstrings; fitting it into that
tree would take more code than this module. Pure standard library; importing it loads nothing.

Types understood: ``int``, ``float``, ``str``, ``bool`` (``--flag/--no-flag``), ``X | None``
(an option left out keeps the config's value), ``tuple[str, ...]`` (comma-separated), and
``parse=callable`` for anything else (it gets the text and may raise ``InputError``).
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
import types
import typing
from collections.abc import Callable
from typing import Any

from bayesgrasp.core.errors import BayesgraspError, InputError

EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED, EXIT_TERMINATED = 1, 2, 130, 143

_MISSING = dataclasses.MISSING


def option(
    default: Any = _MISSING,
    help: str = "",
    *,
    flag: str | None = None,
    metavar: str | None = None,
    choices: tuple[str, ...] | None = None,
    parse: Callable[[str], Any] | None = None,
    default_factory: Any = _MISSING,
    required: bool | None = None,
) -> Any:
    """A dataclass field that is also a command-line option (see the module docstring).

    help: the option's help text; ``(default: X)`` is appended unless it says "default".
    flag: the option string (default ``--`` + the field name with ``-`` for ``_``).
    metavar: the value's name in the usage (default: the flag's, upper case).
    choices: the allowed values (argparse checks them). parse: text -> value, for types the
    module does not convert itself. required: whether the option must be given (default:
    when the field has no default).
    """
    meta = {
        "help": help,
        "flag": flag,
        "metavar": metavar,
        "choices": choices,
        "parse": parse,
        "required": required,
    }
    if default_factory is not _MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=meta)
    if default is _MISSING:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


@dataclasses.dataclass(frozen=True)
class _Opt:
    name: str
    flag: str
    dest: str
    kind: str  # "bool", "tuple", "scalar"
    value_type: Any
    meta: dict


def _unwrap_optional(hint: Any) -> Any:
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and len(args) == 1:
        return args[0]
    return hint


def _format_default(value: Any) -> str:
    if isinstance(value, (tuple, list)):
        return ",".join(str(v) for v in value) if value else "none"
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


class ConfigOptions:
    """The options of config class ``cls``: ``add_to(parser)`` then ``build(args)``.

    only: field names to expose (default: every field declared with ``option``); exclude:
    field names not to expose. dest_prefix: prefix of the argparse destinations, so fields of
    two configs (or a field and a plain flag) never share one.
    """

    def __init__(
        self,
        cls: type,
        *,
        only: tuple[str, ...] | None = None,
        exclude: tuple[str, ...] = (),
        dest_prefix: str | None = None,
    ) -> None:
        self.cls = cls
        prefix = dest_prefix or f"cfg_{cls.__name__.lower()}"
        hints = typing.get_type_hints(cls)
        opts = []
        for f in dataclasses.fields(cls):
            declared = "help" in f.metadata
            if (only is not None and f.name not in only) or f.name in exclude or (only is None and not declared):
                continue
            if not declared:
                raise TypeError(f"{cls.__name__}.{f.name} is not declared with option(...)")
            hint = _unwrap_optional(hints[f.name])
            meta = dict(f.metadata)
            if meta.get("parse") is not None:
                kind, vt = "scalar", str
            elif hint is bool:
                kind, vt = "bool", bool
            elif typing.get_origin(hint) is tuple:
                kind, vt = "tuple", str
            elif hint in (int, float, str):
                kind, vt = "scalar", hint
            else:
                raise TypeError(f"{cls.__name__}.{f.name}: type {hint!r} needs option(parse=...)")
            flag = meta.get("flag") or "--" + f.name.replace("_", "-")
            opts.append(_Opt(f.name, flag, f"{prefix}_{f.name}", kind, vt, meta))
        self.options: tuple[_Opt, ...] = tuple(opts)

    # ------------------------------------------------------------------ parser
    def add_to(self, parser: Any, defaults: Any = None, title: str | None = None) -> None:
        """Add the options to ``parser`` (in an argument group ``title`` when given).

        defaults: an instance of the config whose values the help shows as defaults (for a
        command whose base config is not the class's defaults, e.g. a preset); every option's
        argparse default is None, meaning "not given: keep the base config's value"."""
        target = parser.add_argument_group(title) if title else parser
        fields = {f.name: f for f in dataclasses.fields(self.cls)}
        for o in self.options:
            help_text = o.meta.get("help", "")
            shown = self._default_of(fields[o.name], defaults)
            required = o.meta.get("required")
            if required is None:
                required = shown is _MISSING
            if "default" not in help_text and shown is not _MISSING and shown is not None:
                help_text += f" (default: {_format_default(shown)})"
            kw: dict[str, Any] = {"dest": o.dest, "default": None, "help": help_text}
            if o.kind == "bool":
                target.add_argument(o.flag, action=argparse.BooleanOptionalAction, **kw)
                continue
            if o.meta.get("choices"):
                kw["choices"] = tuple(o.meta["choices"])
            metavar = o.meta.get("metavar") or re.sub(r"^--", "", o.flag).upper().replace("-", "_")
            if o.kind == "tuple" and not o.meta.get("metavar"):
                metavar = f"{metavar}[,{metavar}...]"
            if "choices" not in kw:
                kw["metavar"] = metavar
            target.add_argument(o.flag, type=o.value_type, required=bool(required), **kw)

    @staticmethod
    def _default_of(f: dataclasses.Field, defaults: Any) -> Any:
        if defaults is not None:
            return getattr(defaults, f.name)
        if f.default is not _MISSING:
            return f.default
        if f.default_factory is not _MISSING:
            return f.default_factory()
        return _MISSING

    # ------------------------------------------------------------------ config
    def given(self, args: argparse.Namespace) -> dict[str, Any]:
        """{field: value} of the options the user gave, converted (``parse``, comma lists)."""
        out = {}
        for o in self.options:
            value = getattr(args, o.dest, None)
            if value is None:
                continue
            if o.meta.get("parse") is not None:
                try:
                    value = o.meta["parse"](value)
                except InputError as exc:
                    raise InputError(self.rename(str(exc))) from None
            elif o.kind == "tuple":
                items = [s.strip() for s in value.split(",")]
                if not value.strip() or any(not s for s in items):
                    raise InputError(f"{o.flag} takes comma-separated values, got {value!r}")
                value = tuple(items)
            out[o.name] = value
        return out

    def build(self, args: argparse.Namespace, base: Any = None, **extra: Any) -> Any:
        """The config the arguments ask for; InputError naming the flag when a value is bad.

        base: None (the class's defaults), a config instance (``dataclasses.replace`` of it) or
        a callable taking keyword overrides (a preset constructor such as ``TrainConfig.quick``).
        extra: further field values that are not options (e.g. built from several flags)."""
        values = {**self.given(args), **extra}
        try:
            if base is None:
                return self.cls(**values)
            if dataclasses.is_dataclass(base) and not isinstance(base, type):
                return dataclasses.replace(base, **values)
            return base(**values)
        except InputError as exc:
            raise type(exc)(self.rename(str(exc))) from None

    def rename(self, message: str) -> str:
        """``message`` with ``Cls.field`` (anywhere) and a leading ``field`` written as its flag."""
        for o in self.options:
            message = re.sub(rf"\b{self.cls.__name__}\.{o.name}\b", o.flag, message)
            message = re.sub(rf"^{o.name}\b", o.flag, message)
        return message

    def flag(self, name: str) -> str:
        """The flag of field ``name``."""
        return next(o.flag for o in self.options if o.name == name)


# ---------------------------------------------------------------------------------------------
# The parser and the error handling every command shares (``bayesgrasp ...`` and the
# ``python -m bayesgrasp.benchmarks.*`` scripts)


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the descriptions' line breaks and shows every option's default (unless its help
    already mentions it, or it has none: None, off, an empty list)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            action.option_strings
            and "default" not in text
            and "%(default)" not in text
            and default is not None
            and default is not False
            and default != argparse.SUPPRESS
            and not (isinstance(default, (list, tuple)) and not default)
            and not isinstance(action, argparse._VersionAction)
        ):
            shown = ",".join(map(str, default)) if isinstance(default, (list, tuple)) else "%(default)s"
            text += f" (default: {shown})"
        return text


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) and the help formatter above."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # one line, exit 2, as argparse does, but shorter
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def run_guarded(
    prog: str | Callable[[], str],
    body: Callable[[], int | None],
    interrupted: Callable[[], str | None] | None = None,
) -> int:
    """Run ``body`` and turn what the user can act on into one line on stderr and an exit status:
    InputError 2, another BayesgraspError 1, an OS error 1 (the path and the cause), Ctrl-C 130
    (with ``interrupted()``: what was kept and how to go on; default "nothing was written").
    SIGTERM (``kill PID``, a cluster scheduler ending a job) is handled as Ctrl-C is, exit 143:
    Python's default would end the process at once and leave its worker processes running.
    ``prog`` (or a callable giving it, once known) starts the line."""
    import signal
    import threading

    from bayesgrasp.core.outputs import os_error_line

    terminated: list[int] = []

    def on_sigterm(signum, frame) -> None:
        terminated.append(signum)
        raise KeyboardInterrupt

    in_main = threading.current_thread() is threading.main_thread()  # signal handlers live there only
    previous_sigterm = signal.signal(signal.SIGTERM, on_sigterm) if in_main else None

    def say(text: str) -> None:
        print(f"{prog() if callable(prog) else prog}: {text}", file=sys.stderr)

    previous_hook = sys.unraisablehook

    def unraisable(info) -> None:
        # A Ctrl-C that lands in a finalizer (a weakref callback, __del__) is printed as
        # "Exception ignored in ..." and lost; raise it again in the main flow instead.
        if isinstance(info.exc_value, KeyboardInterrupt):
            # Raise it again from another thread, a moment later: interrupt_main() called here
            # would raise inside this hook (the main thread), where it is lost once more.
            import _thread
            import threading

            threading.Timer(0.05, _thread.interrupt_main).start()
            return
        previous_hook(info)

    sys.unraisablehook = unraisable
    try:
        return int(body() or 0)
    except InputError as exc:
        say(f"error: {exc}")
        return EXIT_USAGE
    except BayesgraspError as exc:
        say(f"error: {exc}")
        return EXIT_FAILED
    except KeyboardInterrupt:
        kept = None
        try:
            kept = interrupted() if interrupted is not None else None
        except Exception:  # the message must not fail; say the least
            kept = "outputs may be incomplete"
        say(f"{'terminated' if terminated else 'interrupted'}; {kept or 'nothing was written'}")
        return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
    except OSError as exc:
        say(f"error: {os_error_line(exc)}")
        return EXIT_FAILED
    finally:
        sys.unraisablehook = previous_hook
        if in_main:
            signal.signal(signal.SIGTERM, previous_sigterm)
