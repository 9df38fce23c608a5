"""Errors voxbake reports to users as one clear line (the CLI prints str(error))."""


class VoxbakeError(Exception):
    """Base of every error meant for the user rather than a traceback."""


class ParameterError(VoxbakeError, ValueError):
    """A parameter is of the wrong type, out of its range, or unknown."""


class DeviceError(VoxbakeError):
    """No OpenCL platform, or no device matching the request."""


class KernelBuildError(VoxbakeError):
    """An OpenCL program failed to build; the message carries the build log."""


class GridTooLargeError(VoxbakeError):
    """A requested bake does not fit in host or device memory."""


class OutputError(VoxbakeError):
    """An output path is unwritable or of an unknown format."""


class Terminated(BaseException):
    """SIGTERM or SIGHUP, raised in the main thread like KeyboardInterrupt for SIGINT, so that it
    unwinds through atomic_output (which removes its temporary) and no `except Exception`
    swallows it."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


# The signal the command line's handlers raised and nothing has reported yet. A library may
# swallow the exception (pxr's module set-up caught a SIGTERM that landed in its import and the
# bake ran on to exit 0), so it is also kept here and raised again where files are committed.
_PENDING_SIGNAL: list[int] = []


def signal_arrived(signum: int) -> None:
    """Record `signum` and raise its exception (KeyboardInterrupt for SIGINT, else Terminated)."""
    import signal

    _PENDING_SIGNAL[:] = [signum]
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise Terminated(signum)


def raise_if_signalled() -> None:
    """Raise again a signal whose exception something swallowed (see signal_arrived)."""
    if _PENDING_SIGNAL:
        signal_arrived(_PENDING_SIGNAL[0])


def signal_reported() -> None:
    """The pending signal has reached the user (or a new command starts): forget it."""
    _PENDING_SIGNAL.clear()


def not_a_file(path, what: str | None = None) -> str:
    """Why `path`, which is not a regular file, cannot be read as a `what` (the message's tail):
    missing, a folder, or a pipe, device or socket (which "no such file" misnamed)."""
    import os
    import stat

    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return f"no such {what or 'file'}"
    except OSError as err:  # a loop of links, a name too long, a folder we may not enter
        return f"cannot be read ({err.strerror or type(err).__name__})"
    kind = "a folder" if stat.S_ISDIR(mode) else "a pipe, a device or a socket"
    return f"is {kind}, not a regular file" + (f" ({what} wanted)" if what else "")
