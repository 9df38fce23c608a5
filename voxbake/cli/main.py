"""voxbake's command line: a thin layer over the public API.

``main(argv)`` is callable from tests and returns the exit code (only --help and --version
leave through SystemExit, with 0). Errors print one line on stderr: exit 2 for usage errors
(argparse's and the commands' own alike, after a one-line pointer to the command's --help),
1 for failures, 130 on Ctrl-C, 128 + the signal's number on SIGTERM (143) and SIGHUP
(129); ``--debug`` shows the traceback instead. An error nobody foresaw is still one line: its
type and message, and a pointer to ``--debug``.
"""

from __future__ import annotations

import argparse
import contextlib
import contextvars
import errno
import os
import re
import signal
import sys
import threading

from voxbake.version import __version__
from voxbake.errors import Terminated, VoxbakeError, raise_if_signalled, signal_arrived, signal_reported
from voxbake.extras import missing_extra
from voxbake.cli import analyze, bake, bench, deform, devices, inspect, listing, synth, terrain, uvbake
from voxbake.cli.options import DEVICE_TEXT

# argparse takes "-1e-3" for an option (its negative-number pattern knows no exponent), so
# `--bounds -1e-3 0 0 1 1 1` failed with "expected 6 arguments"; numbers in any float notation
# are values here, and so are -inf and -nan (refused then as not finite, with the parameter's
# name). No option of ours looks like a number, which this relies on.
_NEGATIVE_NUMBER = re.compile(r"^-((\d+\.?\d*|\.\d+)([eE][-+]?\d+)?|inf|infinity|nan)$", re.IGNORECASE)
HANDLED_SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))


class UsageError(Exception):
    """A usage error; `prog` names the parser that found it (None: the command's)."""

    def __init__(self, message: str, prog: str | None = None):
        super().__init__(message)
        self.prog = prog


NO_DEVICE = {"inspect", "list", "show", "devices"}  # commands that read files or print tables only


# The options given so far in the parse under way, by destination: one record for the whole
# command line, so that an option a subcommand defines again (synth's --device, before and
# after its method) is one option too.
_GIVEN: contextvars.ContextVar[set | None] = contextvars.ContextVar("voxbake_options_given", default=None)


class _StoreOnce(argparse._StoreAction):
    """argparse's default action, but an option given twice is refused: with "the last one
    wins", `--save-job a.toml --save-job b.toml` ignored the first."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = _GIVEN.get()
        if option_string is not None and given is not None:
            if self.dest in given:
                parser.error(f"{'/'.join(self.option_strings)} is given twice; give it once")
            given.add(self.dest)
        super().__call__(parser, namespace, values, option_string)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        # no abbreviations: `--size` taken for `--sizes` would change meaning the day an option
        # named like it is added, and scripts should say what they mean
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER
        self.register("action", None, _StoreOnce)

    def parse_known_args(self, args=None, namespace=None):
        if _GIVEN.get() is not None:  # a subcommand's parser, inside the command line's parse
            return super().parse_known_args(args, namespace)
        token = _GIVEN.set(set())
        try:
            return super().parse_known_args(args, namespace)
        finally:
            _GIVEN.reset(token)

    def error(self, message):
        # argparse would print this parser's whole usage (a dozen lines) and exit: main prints
        # the one line a command's own usage errors print, and returns 2
        raise UsageError(message, self.prog)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="voxbake", description="Bake procedural solid textures with OpenCL into OpenVDB and OpenEXR volumes.",
        epilog="run 'voxbake COMMAND --help' for a command's options and an example")
    parser.add_argument("--version", action="version", version=f"voxbake {__version__}")
    common = _Parser(add_help=False)
    common.add_argument("--device", type=DEVICE_TEXT, help="OpenCL device: index from 'voxbake devices' or part of "
                                         "its name (default: $VOXBAKE_DEVICE, else PoCL's CPU)")
    common.add_argument("--quiet", "-q", action="store_true", help="print only results")
    common.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True,
                                parser_class=lambda **kw: _Parser(
                                    parents=[common], formatter_class=argparse.RawDescriptionHelpFormatter, **kw))
    for module in (analyze, bake, bench, deform, devices, inspect, listing, synth, terrain, uvbake):
        module.add_parser(sub)
    for command_parser in sub.choices.values():  # a usage error prints its command's usage
        command_parser.set_defaults(command_parser=command_parser)
    return parser


def _raise_signal(signum, frame):
    signal_arrived(signum)  # raises; kept in case a library swallows it


@contextlib.contextmanager
def _signals_raise():
    """SIGTERM and SIGHUP raise Terminated while a command runs, SIGINT KeyboardInterrupt (main
    thread only; the previous handlers come back afterwards, so tests calling main() keep
    theirs). A signal ignored when the command starts stays ignored, as Python leaves an
    inherited ignored SIGINT: `nohup` ignores SIGHUP for a bake meant to outlive its terminal,
    and a shell ignores SIGINT for its background jobs."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    signal_reported()  # a new command: nothing pending
    wanted = {**{s: _raise_signal for s in HANDLED_SIGNALS}, signal.SIGINT: _raise_signal}
    previous = {s: signal.signal(s, handler) for s, handler in wanted.items()
                if signal.getsignal(s) != signal.SIG_IGN}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def _silence_stdout() -> None:
    """After stdout failed (closed pipe, full disk), point it at /dev/null so the interpreter's
    last flush at exit neither fails again nor prints "Exception ignored"."""
    with contextlib.suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def _say(text: str) -> None:
    with contextlib.suppress(OSError, ValueError):
        print(text, file=sys.stderr)


def _is_stdout_error(err: OSError) -> bool:
    return isinstance(err, BrokenPipeError) or err.errno in (errno.ENOSPC, errno.EIO, errno.EPIPE, errno.EDQUOT) \
        and getattr(err, "filename", None) is None


def _usable_streams() -> bool:
    """Make the standard streams safe to print on: a closed stderr (2>&-) takes our lines to
    /dev/null (print with file=None would send them to stdout, into a JSON reader); names that
    the streams' encoding cannot hold (PYTHONIOENCODING=ascii) are escaped instead of failing
    after the work. False when stdout is closed (>&-): what a command prints has nowhere to go."""
    if sys.stderr is None:
        sys.stderr = open(os.devnull, "w")
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(AttributeError, ValueError, OSError):  # a test's capture has no reconfigure
            stream.reconfigure(errors="backslashreplace")
    return sys.stdout is not None


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(argv)
    finally:  # a signal kept for a command never outlives it (scripts and tests call main again)
        signal_reported()


def _main(argv: list[str] | None) -> int:
    if not _usable_streams():
        _say("voxbake: error: standard output is closed; give it somewhere to go (>/dev/null discards "
             "what voxbake prints)")
        return 1
    parser = build_parser()
    try:
        args, extras = parser.parse_known_args(argv)
    except UsageError as err:
        return _usage_failure(_before_any_command(err, sys.argv[1:] if argv is None else argv), err.prog)
    except OSError as err:  # --help or --version into a closed pipe or a full disk
        _silence_stdout()
        if isinstance(err, BrokenPipeError):
            return 0
        _say(f"voxbake: error: cannot write the output to stdout ({err.strerror or err})")
        return 1
    command = f"voxbake {args.command}"
    if extras:  # argparse would name the top level; they are the command's
        return _usage_failure(UsageError(f"unrecognized arguments: {' '.join(extras)}"), args.command_parser.prog)

    def usage_error(message: str):
        raise UsageError(message)

    args.usage_error = usage_error
    try:
        if args.device is not None and args.command in NO_DEVICE and getattr(args, "warm", None) is None:
            usage_error(f"--device does not apply to {args.command}: it opens no OpenCL device")
        with _signals_raise():
            code = args.run(args)
            sys.stdout.flush()  # a full or closed stdout fails here, inside our handlers
            raise_if_signalled()  # a signal some library swallowed still ends the command as one
        return code
    except UsageError as err:
        return _usage_failure(err, args.command_parser.prog)
    except VoxbakeError as err:
        if args.debug:
            raise
        _say(f"{command}: error: {err}")
        return 1
    except KeyboardInterrupt:
        _finish_queues()
        if args.debug:
            raise
        _quiet_destructors()
        _say(f"{command}: interrupted")
        return 130
    except Terminated as err:
        _finish_queues()
        if args.debug:
            raise
        _quiet_destructors()
        _say(f"{command}: terminated by {signal.Signals(err.signum).name}")
        return 128 + err.signum
    except BrokenPipeError:  # `voxbake list | head`: the reader left; not an error of ours
        _silence_stdout()
        with contextlib.suppress(OSError, ValueError):
            sys.stderr.close()
        return 0
    except MemoryError as err:
        if args.debug:
            raise
        _say(f"{command}: error: out of memory (MemoryError{': ' + str(err) if str(err) else ''}); "
             "use a smaller grid, or --streamed or --sparse bakes")
        return 1
    except OSError as err:
        if args.debug:
            raise
        if _is_stdout_error(err):
            _silence_stdout()
            _say(f"{command}: error: cannot write the output to stdout ({err.strerror})")
            return 1
        _say(f"{command}: error: unexpected {type(err).__name__}: {_one_line(err)} "
             "(run again with --debug for the traceback)")
        return 1
    except Exception as err:  # the last resort: still one line, and the way to the details
        if args.debug:
            raise
        extra = missing_extra(err) if isinstance(err, ModuleNotFoundError) else None
        if extra:
            _say(f"{command}: error: {extra}")
            return 1
        _say(f"{command}: error: unexpected {type(err).__name__}: {_one_line(err)} "
             "(run again with --debug for the traceback)")
        return 1


def _before_any_command(err: UsageError, argv: list[str]) -> UsageError:
    """argparse parses the top level first, so `voxbake -x` was told only that COMMAND is
    missing: options that no command follows are named as what is wrong."""
    unknown = [a for a in argv if a.startswith("-") and a not in ("-h", "--help", "--version")]
    if unknown and not any(not a.startswith("-") for a in argv):
        return UsageError(f"unrecognized arguments: {' '.join(unknown)}, and no COMMAND: the options "
                          f"follow a command (run 'voxbake --help' for the commands)", err.prog)
    return err


def _usage_failure(err: UsageError, prog: str) -> int:
    """The usage in one line (a command's full usage runs to a dozen): a pointer to its --help,
    then the error, both naming the (sub)command `prog`; exit code 2."""
    _say(f"usage: {prog} ... (run '{prog} --help' for its options)")
    _say(f"{prog}: error: {err}")
    return 2


def _quiet_destructors() -> None:
    """After a signal the process is leaving: an interrupt can leave a library's object half
    made (pytools' persistent dict, stopped inside its __init__, under pyopencl's build), and
    its destructor's complaint when the traceback is dropped, here or at exit, would be noise
    after our one line."""
    sys.unraisablehook = lambda unraisable: None


def _finish_queues() -> None:
    """After a signal, before leaving (with --debug too): wait for kernels still running
    (voxbake.opencl.runtime.finish_queues)."""
    if "voxbake.opencl.runtime" in sys.modules:  # no device opened: nothing runs
        sys.modules["voxbake.opencl.runtime"].finish_queues()


def _one_line(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return (text[:300] + "...") if len(text) > 300 else (text or "(no message)")
