"""SIGINT, SIGTERM and SIGHUP at several moments of a bake, the write included.

`python -m voxbake bake` runs in a child process; the signal comes while it bakes (no temporary
yet), while it writes (the temporary exists) and, for the handlers' own sake, just after start.
Whatever the moment: no partial file under the final name, no temporary left; exit 128 + the
signal's number (SIGINT: 130) and one line on stderr when the command saw the signal. A write in
flight is let finish (the job runner waits for it), so a signal during the write leaves that
file complete; one before it leaves no file.
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from voxbake.files.verify import read_vdb_descriptors

ROOT = Path(__file__).resolve().parent.parent
SIGNALS = [signal.SIGINT, signal.SIGTERM, signal.SIGHUP]
EXPECTED_CODE = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGHUP: 129}
WORDS = {signal.SIGINT: "interrupted", signal.SIGTERM: "terminated by SIGTERM", signal.SIGHUP: "terminated by SIGHUP"}


def _start(out: Path, res: int = 160, octaves: int = 3):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    # a streamed bake writes a tree that takes a moment to compress: a window for "during the write"
    return subprocess.Popen([sys.executable, "-m", "voxbake", "bake", "perlin", "--fractal", "fbm", "--octaves",
                             str(octaves), "--bounds", "0", "0", "0", "1", "1", "1", "--res", str(res), "--streamed",
                             "-q", "-o", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            cwd=ROOT)


def _temporaries(folder: Path):
    return [p for p in folder.iterdir() if ".part" in p.name]


def _check_outcome(proc, out: Path, sig, stderr: str):
    folder = out.parent
    assert _temporaries(folder) == [], "a temporary was left behind"
    if proc.returncode == 0:  # the signal came after the rename: the file is complete
        grids, size = read_vdb_descriptors(out)
        assert grids[-1].end_pos == size
        return "completed"
    if out.exists():  # renamed into place: complete, whatever the exit
        grids, size = read_vdb_descriptors(out)
        assert grids[-1].end_pos == size, "a partial file under the final name"
        if proc.returncode == EXPECTED_CODE[sig]:  # seen during the write, which was let finish
            assert stderr.strip().splitlines() == [f"voxbake bake: {WORDS[sig]}"], stderr
            return "stopped after the write"
        return "completed"
    if proc.returncode == -sig:  # before voxbake installed its handlers: nothing was written yet
        return "killed early"
    assert proc.returncode == EXPECTED_CODE[sig], (proc.returncode, stderr)
    lines = stderr.strip().splitlines()
    if lines == [f"voxbake: {WORDS[sig]}"]:  # while Python was still importing voxbake
        return "stopped early"
    assert lines == [f"voxbake bake: {WORDS[sig]}"], stderr
    return "stopped"


@pytest.mark.parametrize("sig", SIGNALS, ids=lambda s: s.name)
def test_signal_while_baking(tmp_path, sig):
    out = tmp_path / "o.vdb"
    # a bake that lasts (16 octaves of 256^3: seconds here, about a second on a fast CPU), so the
    # signal finds it baking however fast the kernels are
    proc = _start(out, res=256, octaves=16)
    # wait until the OpenCL runtime (PoCL) is loaded: the bake is under way, no file exists yet
    while proc.poll() is None and not _uses_opencl(proc.pid):
        time.sleep(0.01)
    time.sleep(0.05)
    assert _temporaries(tmp_path) == []
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=120)
    assert _check_outcome(proc, out, sig, stderr) == "stopped"


def test_signals_ignored_at_start_stay_ignored(tmp_path):
    """A bake started with SIGHUP and SIGINT ignored (`nohup`, a shell's background job) keeps
    them ignored: a hangup and a Ctrl-C to it while it writes leave it running to a complete
    file and exit 0. (Sent once its temporary exists: a signal during a driver's compile still
    ends that build, through LLVM's own handlers, which remove the file being compiled.)"""
    out = tmp_path / "o.vdb"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def ignore():
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
        signal.signal(signal.SIGINT, signal.SIG_IGN)

    proc = subprocess.Popen([sys.executable, "-m", "voxbake", "bake", "perlin", "--fractal", "fbm", "--octaves",
                             "3", "--bounds", "0", "0", "0", "1", "1", "1", "--res", "192", "--streamed", "-q",
                             "-o", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT,
                            preexec_fn=ignore)
    while proc.poll() is None and not _temporaries(tmp_path):
        time.sleep(0.002)
    proc.send_signal(signal.SIGHUP)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0 and stderr == "", stderr
    grids, size = read_vdb_descriptors(out)
    assert grids[-1].end_pos == size and _temporaries(tmp_path) == []


@pytest.mark.parametrize("sig", SIGNALS, ids=lambda s: s.name)
def test_signal_during_the_write(tmp_path, sig):
    """Signal as soon as the temporary appears; retried when the write won the race. The job
    runner lets a write in flight finish (voxbake.job.run), so the command stops with its one
    line and leaves that file complete, or (signal seen before the write) leaves none."""
    outcomes = []
    for attempt in range(4):
        out = tmp_path / f"o{attempt}.vdb"
        proc = _start(out, res=192)
        while proc.poll() is None and not _temporaries(tmp_path):
            time.sleep(0.002)
        proc.send_signal(sig)
        _, stderr = proc.communicate(timeout=120)
        outcomes.append(_check_outcome(proc, out, sig, stderr))
        if outcomes[-1] in ("stopped", "stopped after the write"):
            break
    assert outcomes[-1] in ("stopped", "stopped after the write"), outcomes


@pytest.mark.parametrize("sig", SIGNALS, ids=lambda s: s.name)
def test_signal_right_after_start(tmp_path, sig):
    out = tmp_path / "o.vdb"
    proc = _start(out, res=32)
    time.sleep(0.3)
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=120)
    assert _check_outcome(proc, out, sig, stderr) in ("stopped", "stopped early", "killed early", "completed",
                                                      "stopped after the write")
    assert "Traceback" not in stderr


def _uses_opencl(pid: int) -> bool:
    try:
        return "libpocl" in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_ends_the_warm_and_its_workers(tmp_path, sig):
    """`voxbake devices --warm` bakes in worker processes: Ctrl-C (to the whole process group,
    as a terminal sends it) or SIGTERM (to voxbake alone) ends them too, at once rather than
    after their bakes, with voxbake's one line and no worker traceback, and leaves no worker
    running."""
    import psutil

    if len(os.sched_getaffinity(0)) < 2:
        pytest.skip("one core: the warm bakes in its own process, with no workers")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "POCL_CACHE_DIR": str(tmp_path)}  # a cold cache: seconds of work
    proc = subprocess.Popen([sys.executable, "-m", "voxbake", "devices", "--warm", "value_linear", "value_cubic"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT,
                            start_new_session=True)
    parent = psutil.Process(proc.pid)
    deadline = time.monotonic() + 60

    def workers():  # not multiprocessing's resource tracker beside them
        return [c for c in parent.children() if "spawn_main" in " ".join(c.cmdline())]

    while len(workers()) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)  # the workers' own start (spawned: a fresh interpreter each)
    assert len(workers()) >= 2, "the warm ended before its workers started"  # 4 jobs: 2 to 4 workers
    time.sleep(0.2)  # into their imports (a job's import and cold build take seconds)
    started = workers()
    if sig == signal.SIGINT:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == EXPECTED_CODE[sig], stderr
    assert stderr.strip().splitlines() == [f"voxbake devices: {WORDS[sig]}"], stderr
    gone, alive = psutil.wait_procs(started, timeout=10)
    assert alive == []
    # ended, not let finish their jobs first (each would have left its program in the cache)
    assert len(list(tmp_path.rglob("program.bc"))) < 2


def test_a_signal_a_library_swallows_still_stops_the_next_write(tmp_path):
    """pxr's module set-up caught the SIGTERM raised in its import, and the bake ran on to exit 0
    with its stage written: the signal is kept and raised again where a file is committed."""
    from voxbake import errors
    from voxbake.files.atomic import atomic_output

    _swallow_sigterm()
    try:
        with pytest.raises(errors.Terminated):
            with atomic_output(tmp_path / "a.txt") as tmp:
                tmp.write_text("x")
        assert list(tmp_path.iterdir()) == []
    finally:
        errors.signal_reported()


def _swallow_sigterm():
    """What pxr's module set-up did: the handler's exception raised and caught."""
    from voxbake import errors

    try:
        errors.signal_arrived(signal.SIGTERM)
    except errors.Terminated:
        pass


def _list_runs(monkeypatch, run):
    """`voxbake list` running `run(args)` instead of its own."""
    import voxbake.cli.main as cli_main

    real_build = cli_main.build_parser

    def build():
        parser = real_build()
        parser._subparsers._group_actions[0].choices["list"].set_defaults(run=run)
        return parser

    monkeypatch.setattr(cli_main, "build_parser", build)


def test_a_swallowed_signal_ends_the_command_as_one(monkeypatch, capsys):
    """A command whose run swallowed the signal's exception still ends with its one line and
    128 + the signal's number."""
    from voxbake import errors
    from voxbake.cli.main import main

    _list_runs(monkeypatch, lambda args: _swallow_sigterm() or 0)
    assert main(["list", "noises"]) == 143
    assert capsys.readouterr().err.strip() == "voxbake list: terminated by SIGTERM"
    assert not errors._PENDING_SIGNAL


def test_a_kept_signal_lets_a_writer_thread_finish_its_write(tmp_path):
    """The runner waits for the write in flight on a signal: its thread's commit must not
    raise the kept signal (that removed a frame the docs promise complete)."""
    import threading

    from voxbake import errors
    from voxbake.files.atomic import atomic_output

    def write():
        with atomic_output(tmp_path / "frame.txt") as tmp:
            tmp.write_text("x")

    try:
        _swallow_sigterm()
        worker = threading.Thread(target=write)
        worker.start()
        worker.join()
        assert (tmp_path / "frame.txt").read_text() == "x"
    finally:
        errors.signal_reported()


def test_a_kept_signal_never_outlives_the_command(monkeypatch, capsys):
    from voxbake import errors
    from voxbake.cli.main import main
    from voxbake.errors import OutputError

    def swallow_then_fail(args):
        _swallow_sigterm()
        raise OutputError("x.vdb: cannot write there")

    _list_runs(monkeypatch, swallow_then_fail)
    assert main(["list", "noises"]) == 1
    assert not errors._PENDING_SIGNAL
