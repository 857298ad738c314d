"""Command-line front end: ``shapemorph features | match | morph | batch | align | studio | demo``.

One module per command, each a thin layer over the public library API:
its ``NAME``, ``HELP`` and ``DESCRIPTION``, ``add_options`` declaring its options (the shared groups are in
:mod:`~shapemorph.cli.options`, their value parsers in
:mod:`~shapemorph.cli.arguments`), optionally ``complete_options`` filling in
defaults that depend on other options, and ``run`` does the work through
:mod:`~shapemorph.cli.session`.  Library errors become one line on stderr
and exit code 1; usage errors exit with 2 (argparse); success is 0.
"""

from __future__ import annotations

import argparse
import os
import sys

from shapemorph.cli import align, batch, demo, features, match, morph, studio
from shapemorph.cli.session import (EXIT_FAILURE, EXIT_USAGE, Failure, Reporter, UsageError, check_outputs_early,
                                    one_line)
from shapemorph.errors import ShapemorphError
from shapemorph.interrupts import (EXIT_TERMINATED, Terminated, forget_caught_interrupt, interruption_in_c_call,
                                   leave_stdout, signals_as_interrupts, stdout_closed)

__all__ = ["build_parser", "main"]

# In the order ``--help`` lists them.
_COMMANDS = {"features": features.run, "match": match.run, "morph": morph.run, "batch": batch.run,
             "align": align.run, "studio": studio.run, "demo": demo.run}
_MODULES = (features, match, morph, batch, align, studio, demo)
_BY_NAME = {module.NAME: module for module in _MODULES}
_SUBPARSERS: dict[str, argparse.ArgumentParser] = {}


class _Parser(argparse.ArgumentParser):
    """argparse with short usage errors: the command's synopsis, the error, and where the options are listed.

    An option misspelled gets the nearest real ones suggested.
    """

    commands: dict[str, argparse.ArgumentParser] = {}
    argv: list[str] = []

    def parse_known_args(self, args=None, namespace=None):  # noqa: ANN001, ANN201 - argparse's signature
        if self.commands:  # the words given, so that an error can name the command they are for
            self.argv = list(sys.argv[1:] if args is None else args)
        return super().parse_known_args(args, namespace)

    def error(self, message: str):  # noqa: ANN201 - argparse's signature
        target = self
        if self.commands:  # the top-level parser reports what a command left over
            named = [a for a in self.argv if a in self.commands]
            target = self.commands[named[0]] if named else self
        if message.startswith("unrecognized arguments:"):
            hints = _suggestions(target, message.split(":", 1)[1].split())
            if hints:
                message += f" (did you mean {' or '.join(hints)}?)"
        self.exit(2, f"{short_usage(target)}\n{target.prog}: error: {message}\n")


def _suggestions(parser: argparse.ArgumentParser, words: list[str]) -> list[str]:
    """The options of ``parser`` nearest to the unknown ``--options`` among ``words``."""
    import difflib

    known = [o for a in parser._actions for o in a.option_strings if o.startswith("--")]
    out: list[str] = []
    for word in words:
        if word.startswith("--"):
            for hint in difflib.get_close_matches(word.split("=", 1)[0], known, n=2, cutoff=0.7):
                if hint not in out:
                    out.append(hint)
    return out


def short_usage(parser: argparse.ArgumentParser) -> str:
    """``usage: PROG [options] ARGS -o OUTPUT`` and where every option is listed, in two lines."""
    parts = [parser.prog]
    if any(a.option_strings and not a.required for a in parser._actions):
        parts.append("[options]")
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            parts.append(a.metavar or "COMMAND")
        elif not a.option_strings and a.nargs != argparse.SUPPRESS:
            name = a.metavar or a.dest.upper()
            parts.append({"*": f"[{name} ...]", "+": f"{name} [{name} ...]", "?": f"[{name}]"}.get(a.nargs, name))
        elif a.required:
            parts.append(f"{a.option_strings[0]} {a.metavar or a.dest.upper()}")
    return f"usage: {' '.join(parts)}\n({parser.prog} --help lists every option)"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests)."""
    parser = _Parser(
        prog="shapemorph",
        description="Morph one 2D shape into another: automatic feature matching and hierarchical interpolation.",
        epilog="Exit codes: 0 success, 1 bad input or failure (one line naming the file), 2 usage error, "
               "141 (quietly) when the reader of standard output goes away, as with | head.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    _SUBPARSERS.clear()
    for module in _MODULES:
        module.add_options(sub.add_parser(module.NAME, help=module.HELP, description=module.DESCRIPTION))
    _SUBPARSERS.update(sub.choices)
    parser.commands = dict(sub.choices)
    return parser


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("shapemorph")
    except Exception:  # pragma: no cover - not installed
        return "unknown"


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    A reader of standard output that goes away (``| head``) ends the run
    quietly with exit code 141, as SIGPIPE would.
    """
    try:
        code = _main(argv)
        sys.stdout.flush()  # here, not at exit, so that a closed pipe is noticed
        return code
    except BrokenPipeError:
        if stdout_closed():
            return leave_stdout()
        print("shapemorph: error: broken pipe", file=sys.stderr)
        return EXIT_FAILURE
    finally:
        forget_caught_interrupt()  # an interrupt caught here must not end python -m with SIGINT


def _as_option(message: str, parser: argparse.ArgumentParser | None) -> str:
    """A library message that starts with a parameter's name (``contour_pairs: ...``) named as the
    command's option (``--contour-pairs: ...``), where the command has one of that name."""
    name, sep, rest = message.partition(":")
    if not sep or not name.isidentifier() or parser is None:
        return message
    option = "--" + name.replace("_", "-")
    known = {o for action in parser._actions for o in action.option_strings}
    return f"{option}:{rest}" if option in known else message


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit:  # --help, --version or a usage error: what argparse printed goes out now
        sys.stdout.flush()
        raise
    reporter = Reporter(getattr(args, "quiet", False))
    complete = getattr(_BY_NAME[args.command], "complete_options", None)
    try:
        with signals_as_interrupts():
            if complete is not None:
                complete(args)
            check_outputs_early(args)
            return _COMMANDS[args.command](args, reporter)
    except UsageError as exc:
        print(short_usage(_SUBPARSERS.get(args.command, parser)), file=sys.stderr)
        print(f"shapemorph {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except (ShapemorphError, Failure) as exc:
        print(f"shapemorph: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_FAILURE
    except BrokenPipeError:
        if stdout_closed():
            raise  # the reader of standard output has gone: quietly, in main
        print("shapemorph: error: broken pipe", file=sys.stderr)
        return EXIT_FAILURE
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        print(f"shapemorph: error: {where}{exc.strerror or one_line(exc)}", file=sys.stderr)
        return EXIT_FAILURE
    except Terminated:
        print("shapemorph: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("shapemorph: interrupted", file=sys.stderr)
        return 130
    except (ValueError, MemoryError, RecursionError) as exc:
        message = _as_option(one_line(exc), _SUBPARSERS.get(args.command))
        print(f"shapemorph: error: {message or type(exc).__name__}", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # last resort: never a traceback from the CLI
        stopped = interruption_in_c_call(exc)
        if stopped is not None:
            print(f"shapemorph: {stopped}", file=sys.stderr)
            return EXIT_TERMINATED if stopped == "terminated" else 130
        if os.environ.get("SHAPEMORPH_DEBUG"):
            raise
        print(f"shapemorph: internal error: {type(exc).__name__}: {one_line(exc)} "
              "(set SHAPEMORPH_DEBUG=1 for details)", file=sys.stderr)
        return EXIT_FAILURE
