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
