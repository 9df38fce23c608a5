"""`python -m voxbake` and the `voxbake` command: signal handlers first, then the CLI."""

import os
import signal
import sys

_STARTUP_SIGNALS = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n))


def _stop_while_starting(signum, frame):
    # Nothing is written before the command runs (it installs its own handlers then): leave at
    # once with one line; an exception here would surface inside some extension's import.
    what = "interrupted" if signum == signal.SIGINT else f"terminated by {signal.Signals(signum).name}"
    os.write(2, f"voxbake: {what}\n".encode())
    os._exit(128 + signum)


def run() -> None:
    for s in _STARTUP_SIGNALS:
        if signal.getsignal(s) != signal.SIG_IGN:  # one ignored at start stays so (nohup, `&`)
            signal.signal(s, _stop_while_starting)
    try:
        from voxbake.cli.main import main
    except Exception as err:  # a broken install: a module that is missing or fails as it loads
        if "--debug" in sys.argv[1:]:
            raise
        text = " ".join(str(err).split()) or type(err).__name__
        os.write(2, f"voxbake: error: cannot start: {type(err).__name__}: {text} (a broken or incomplete "
                    "install: run 'make setup' again; --debug shows the traceback)\n".encode(errors="backslashreplace"))
        sys.exit(1)

    sys.exit(main())  # after a signal, main has silenced destructors' complaints (_quiet_destructors)


if __name__ == "__main__":  # not in the worker processes a local Dask cluster spawns
    run()
