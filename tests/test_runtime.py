"""Device choice, the program cache and build errors."""

import os
import subprocess
import sys
import uuid

import pyopencl as cl
import pytest

from voxbake.opencl import programs
from voxbake.errors import DeviceError, KernelBuildError
from voxbake.opencl.runtime import Runtime, _choose, get_runtime, list_devices


def test_default_device_is_pocl_cpu(monkeypatch):
    monkeypatch.delenv("VOXBAKE_DEVICE", raising=False)
    rt = get_runtime()
    assert "Portable Computing Language" in rt.platform.name and rt.is_cpu
    infos = list_devices()
    assert infos[rt.index].label == rt.label
    assert all(d.compute_units >= 1 and d.global_memory_bytes > 0 for d in infos)


def test_device_by_index_name_and_env(monkeypatch):
    rt = get_runtime()
    assert get_runtime(str(rt.index)) is rt
    assert get_runtime("portable") is rt
    monkeypatch.setenv("VOXBAKE_DEVICE", "pthread")
    assert get_runtime() is rt


@pytest.mark.parametrize("spec,words", [("99", ["index 99", "available: 0:"]),
                                        ("no-such-gpu", ["'no-such-gpu'", "available: 0:"])])
def test_bad_device(spec, words):
    with pytest.raises(DeviceError) as err:
        get_runtime(spec)
    for w in words:
        assert w in str(err.value)


def test_same_named_platforms_choose_the_newest(monkeypatch):
    class Fake:
        def __init__(self, name, version, devices=()):
            self.name, self.version, self._devices = name, version, devices

        def get_devices(self):
            return self._devices

    import pyopencl as cl

    class Dev:
        name = "cpu"
        type = cl.device_type.CPU

    old = Fake("Portable Computing Language", "OpenCL 3.0 PoCL 3.0-RC2", [Dev()])
    new = Fake("Portable Computing Language", "OpenCL 3.0 PoCL 3.1+debian", [Dev()])
    monkeypatch.setattr(cl, "get_platforms", lambda: [old, new])
    platform, _, index = _choose(None)
    assert platform is new and index == 0


def test_no_platform_is_one_clear_line(tmp_path):
    env = {**os.environ, "OCL_ICD_VENDORS": str(tmp_path), "OCL_ICD_FILENAMES": ""}
    proc = subprocess.run([sys.executable, "-m", "voxbake", "devices"], env=env,
                          capture_output=True, text=True)
    assert proc.returncode == 1
    assert proc.stderr.strip() == ("voxbake devices: error: no OpenCL platform found: install an OpenCL "
                                   "driver (on Debian: apt-get install pocl-opencl-icd ocl-icd-libopencl1)")
    assert "Traceback" not in proc.stderr


def test_program_cache_on_disk_and_in_memory(tmp_path, monkeypatch):
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(programs, "driver_caches", lambda runtime: False)  # a driver without one
    rt = get_runtime()
    # the points kernel only: a binary is extracted, which compiles every kernel once more
    defines = {"VB_BASIS": "vb_value_linear", "VB_BASIS_D": "vb_value_linear_d",
               "VB_TEST_ONLY": "1", "VB_KERNELS": "8"}
    first = programs.get_program(rt, "vb_bake.cl", defines)
    assert not first.from_disk
    assert (tmp_path / f"{first.key}.bin").is_file()
    assert programs.get_program(rt, "vb_bake.cl", defines) is first  # per context
    assert first.kernel("vb_eval_points") is first.kernel("vb_eval_points")  # kernels kept
    fresh = Runtime(rt.platform, rt.device, rt.index)  # a new context reads the disk cache
    again = programs.get_program(fresh, "vb_bake.cl", defines)
    assert again.from_disk and again.key == first.key
    other = programs.get_program(rt, "vb_bake.cl", {**defines, "VB_PERIODIC": None})
    assert other.key != first.key


def test_pocl_keeps_the_cache(tmp_path, monkeypatch):
    # PoCL caches programs itself; extracting a binary would compile every kernel once more
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    rt = get_runtime()
    defines = {"VB_BASIS": "vb_value_linear", "VB_BASIS_D": "vb_value_linear_d",
               "VB_TEST_ONLY": "2"}
    monkeypatch.setenv("POCL_KERNEL_CACHE", "1")
    assert programs.driver_caches(rt) == ("Portable Computing Language" in rt.platform.name)
    monkeypatch.setenv("POCL_KERNEL_CACHE", "0")
    assert not programs.driver_caches(rt)
    monkeypatch.setenv("POCL_KERNEL_CACHE", "1")
    first = programs.get_program(rt, "vb_bake.cl", defines)
    assert (tmp_path / f"{first.key}.bin").is_file() != programs.driver_caches(rt)
    assert first.kernel("vb_bake_dense") is not None


def test_key_covers_every_included_file(tmp_path, monkeypatch):
    rt = get_runtime()
    key = programs.program_key(rt, "vb_bake.cl", ["-DX=1"])
    kdir = tmp_path / "kernels"
    kdir.mkdir()
    for f in programs.kernels_dir().iterdir():
        if f.suffix in (".cl", ".h"):
            (kdir / f.name).write_bytes(f.read_bytes())
    monkeypatch.setattr(programs, "kernels_dir", lambda: kdir)
    assert programs.program_key(rt, "vb_bake.cl", ["-DX=1"]) == key
    (kdir / "vb_interp.h").write_text((kdir / "vb_interp.h").read_text() + "\n// edit\n")
    assert programs.program_key(rt, "vb_bake.cl", ["-DX=1"]) != key


def test_build_error_shows_the_log(tmp_path, monkeypatch, capfd):
    monkeypatch.setenv("VOXBAKE_CACHE_DIR", str(tmp_path))
    with pytest.raises(KernelBuildError) as err:
        programs.get_program(get_runtime(), "vb_bake.cl",
                             {"VB_BASIS": "vb_no_such_noise", "VB_BASIS_D": "vb_no_such_noise_d"})
    text = str(err.value)
    assert text.startswith("building vb_bake.cl with -DVB_BASIS=vb_no_such_noise")
    assert "use of undeclared identifier 'vb_no_such_noise'" in text  # the compiler's log
    assert list(tmp_path.iterdir()) == []  # nothing cached
    # what the compiler printed on file descriptor 2 went into the error, not beside it
    assert "error" not in capfd.readouterr().err


def test_compiler_output_is_captured_and_stderr_restored(capfd):
    import os
    with programs._compiler_output() as printed:
        os.write(2, b"1 error generated.\n")
    os.write(2, b"after\n")
    assert printed == ["1 error generated.\n"]
    assert capfd.readouterr().err == "after\n"


@pytest.mark.parametrize("width", ["8", "16"])
def test_kernels_build_without_warnings(width):
    """PoCL prints the compiler's warnings on the process's stderr, where a command's one-line
    error message must stand alone (an AVX2 build of 8-lane ulong rows once warned there). A
    define no other build uses makes the driver compile afresh instead of reading its cache. The
    periodic rows are the ones with 64-bit lanes."""
    rt = get_runtime()
    defines = {"VB_BASIS": "vb_perlin_improved", "VB_BASIS_D": "vb_perlin_improved_d",
               "VB_W": width, "VB_TEST_NONCE": uuid.uuid4().hex[:8], "VB_PERIODIC": None}
    built = programs.get_program(rt, "vb_bake.cl", defines).program
    log = built.get_build_info(rt.device, cl.program_build_info.LOG)
    assert "warning" not in log, log
