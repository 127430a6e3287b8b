"""`agclc`: the command line of the front end (check, fmt, dfa), open to more subcommands.

Each subcommand is a `Command`; `main(argv, extra_commands)` adds the caller's (the solver adds `compile`), so
this package never imports the solver. Every subcommand that checks a file (`Command.checks`) takes
`--state-limit N` (`args.state_limit`). The exit codes, `--version`, `--debug` and the mapping of errors to
codes are `agcl_dsl.clitools`'s, shared with `agcl`: 0 fine, 1 `fmt --check` found a difference, 2 a user
error (diagnostics on stderr), 70 an internal error (a "please report" note; the traceback with --debug).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from agcl_dsl.clitools import (
    EXIT_DIFFERS,
    EXIT_INTERNAL,
    EXIT_OK,
    EXIT_USER,
    add_common_arguments,
    run_command,
)
from agcl_dsl.diagnostics import AgclError, Diagnostic, UserError, render_all
from agcl_dsl.files import write_atomic
from agcl_dsl.frontend import check_file, load_model, read_source
from agcl_dsl.ltlf.construct import DEFAULT_STATE_LIMIT
from agcl_dsl.parser import parse_document, scan_comments
from agcl_dsl.printer import format_document


@dataclass(frozen=True, slots=True)
class Command:
    name: str
    help: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]
    checks: bool = True  # it checks a .agcl file (so the objective's DFA is built): it takes --state-limit


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, not {text!r}")
    return value


def add_state_limit(p: argparse.ArgumentParser) -> None:
    """`--state-limit N`: the objective automaton's state limit (E052 above it), added to every subcommand
    that checks a file (the caller's too); pass `args.state_limit` to `check_file`/`load_model`."""
    p.add_argument(
        "--state-limit",
        type=_positive_int,
        default=DEFAULT_STATE_LIMIT,
        metavar="N",
        help=f"refuse objective automata above N states (default {DEFAULT_STATE_LIMIT:,}; each state allowed"
        " may cost about 15 KB and 0.2 ms)",
    )


# ---- check ------------------------------------------------------------------------------------------------
def _check_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", type=Path, help="the .agcl file")


def _check(args: argparse.Namespace) -> int:
    result = check_file(args.file, state_limit=args.state_limit)
    if result.diagnostics:
        print(render_all(result.diagnostics), file=sys.stderr)
    if not result.ok:
        return EXIT_USER
    print(f"{args.file}: ok")
    return EXIT_OK


# ---- fmt ------------------------------------------------------------------------------------------------
def _fmt_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", type=Path, metavar="FILE", help="the .agcl files")
    how = p.add_mutually_exclusive_group()
    how.add_argument(
        "--check", action="store_true", help="print nothing; exit 1 if a file is not canonical (each named)"
    )
    how.add_argument(
        "-i",
        "--in-place",
        "--write",
        dest="in_place",
        action="store_true",
        help="rewrite each file in canonical form (atomically, mode kept)",
    )


def _canonical(path: Path) -> tuple[str, str]:
    """The text of `path` and its canonical form (comments kept); AgclError when it does not parse."""
    text = read_source(path)
    doc, diagnostics = parse_document(text, str(path))
    if doc is None or diagnostics:
        raise AgclError(diagnostics)
    return text, format_document(doc, scan_comments(text, str(path)))


def _fmt(args: argparse.Namespace) -> int:
    if not (args.check or args.in_place) and len(args.files) > 1:
        raise UserError("prints one file; give --check or --in-place for several", code="E301", path="FILE")
    differs = False
    for path in args.files:
        text, canonical = _canonical(path)
        if args.check:
            if canonical != text:
                print(f"{path}: not in canonical form (run `agclc fmt -i {path}`)", file=sys.stderr)
                differs = True
        elif args.in_place:
            if canonical != text:
                try:
                    write_atomic(path, canonical)
                except OSError as e:
                    raise AgclError(
                        [Diagnostic("E008", "error", f"cannot write {path}: {e.strerror}", None)]
                    ) from None
                print(f"{path}: reformatted", file=sys.stderr)
        else:
            sys.stdout.write(canonical)
    return EXIT_DIFFERS if differs else EXIT_OK


# ---- dfa --------------------------------------------------------------------------------------------------
def _dfa_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", type=Path, help="the .agcl file")
    p.add_argument("--format", choices=("dot", "json", "text"), default="text", help="output form (text)")


def _dfa(args: argparse.Namespace) -> int:
    from agcl_dsl.ltlf.render import render_dfa

    model = load_model(args.file, args.state_limit)
    assert model.dfa is not None  # a checked model carries its DFA
    sys.stdout.write(render_dfa(model.dfa, args.format))
    return EXIT_OK


COMMANDS: tuple[Command, ...] = (
    Command("check", "check a .agcl file and report every problem", _check_arguments, _check),
    Command("fmt", "print a .agcl file in canonical form", _fmt_arguments, _fmt, checks=False),
    Command("dfa", "print the minimal DFA of a task's objective", _dfa_arguments, _dfa),
)


def build_parser(commands: tuple[Command, ...]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="agclc", description="AGCL compiler: check .agcl tasks, build their automata and curricula."
    )
    add_common_arguments(parser)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for c in commands:
        p = sub.add_parser(c.name, help=c.help, description=c.help)
        c.add_arguments(p)
        if c.checks:
            add_state_limit(p)
        p.set_defaults(run=c.run)
    return parser


def main(argv: list[str] | None = None, extra_commands: tuple[Command, ...] = ()) -> int:
    return run_command("agclc", build_parser(COMMANDS + extra_commands), argv)


__all__ = ["EXIT_DIFFERS", "EXIT_INTERNAL", "EXIT_OK", "EXIT_USER", "Command", "add_state_limit", "main"]

if __name__ == "__main__":
    sys.exit(main())
