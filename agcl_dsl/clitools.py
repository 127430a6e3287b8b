"""What `agclc` and `agcl` share: the exit codes, `--version`/`--debug`, and the wrapper that runs a command
and maps what it raises to an exit code.

| code | meaning |
|---|---|
| 0 | done |
| 1 | `agclc fmt --check`: the file is not in canonical form |
| 2 | the user's input: a `UserError` (its diagnostics on stderr), or a command line argparse rejects |
| 70 | an internal error, a bug: one line naming the exception (the traceback with `--debug`) |
| 75 | interrupted (Ctrl-C, a dead worker, a failed write); the message says how to continue |

The table is this module's and docs/language.md's ("Exit codes"); the command lines use these names only.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
from collections.abc import Callable, Sequence
from types import ModuleType

from agcl_dsl import __version__
from agcl_dsl.diagnostics import UserError

EXIT_OK = 0
EXIT_DIFFERS = 1
EXIT_USER = 2
EXIT_INTERNAL = 70  # sysexits.h EX_SOFTWARE
EXIT_INTERRUPTED = 75  # sysexits.h EX_TEMPFAIL


class UsageError(UserError):
    """Command-line options that do not fit together, or a value out of bounds; `path` names the option."""

    default_code = "E301"


class MissingDependency(UserError):
    """An optional package or program that an option needs is not installed; the hint says how to get it."""

    default_code = "E302"


class Interrupted(Exception):
    """The command stopped part-way and can be continued; the message says how (exit 75)."""


def require_module(module: str, option: str, install: str) -> ModuleType:
    """Import `module`, or raise MissingDependency (the `option` that needs it, the `install` hint)."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependency(
            f"needs the {module} package, which is not installed ({exc})", path=option, hints=(install,)
        ) from None


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """`--version` (the installed distribution's, from its metadata) and `--debug`."""
    parser.add_argument(
        "--version", action="version", version=f"{parser.prog} {__version__}", help="print the version"
    )
    parser.add_argument("--debug", action="store_true", help="show the traceback of an internal error")


def _forget_handled_interrupt() -> None:
    """Tell CPython the Ctrl-C was handled. CPython (3.8 on) sets a flag when a KeyboardInterrupt leaves any
    `exec`/`eval` of a string, even one a caller catches later (dataclasses and namedtuple build their methods
    that way, so a Ctrl-C during a lazy import trips it), and under `python -m` the interpreter then ends
    itself by SIGINT (returncode -2) instead of with our exit code. Every exec of a string clears the flag
    first, so an empty one forgets the interrupt we handled."""
    exec("")


def run_command(
    prog: str,
    parser: argparse.ArgumentParser,
    argv: Sequence[str] | None,
    interrupted: Callable[[argparse.Namespace], str] = lambda args: "",
) -> int:
    """Parse `argv`, call `args.run(args)` and return its exit code, mapping what it raises: a `UserError` to
    2 (its diagnostics), `Interrupted` and Ctrl-C to 75 (Ctrl-C's message is `interrupted(args)`, how to
    continue), anything else to 70 with the traceback only under `--debug`."""
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except UserError as exc:
        print(exc.render(), file=sys.stderr)
        return EXIT_USER
    except Interrupted as exc:
        print(f"{prog}: stopped: {exc}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except KeyboardInterrupt:
        how = interrupted(args)
        print(f"{prog}: interrupted" + (f"; {how}" if how else ""), file=sys.stderr)
        _forget_handled_interrupt()
        return EXIT_INTERRUPTED
    except Exception as exc:  # everything else is a bug of ours
        debug = getattr(args, "debug", False)
        if debug:
            traceback.print_exc()
        print(
            f"{prog}: internal error ({type(exc).__name__}: {exc}); please report it with the input"
            + ("" if debug else f" (rerun with `{prog} --debug ...` for the traceback)"),
            file=sys.stderr,
        )
        return EXIT_INTERNAL
