"""What a bake reports and refuses about its results (a fifth probe, sixteenth pass): half
floats that would keep a field as zeros, masks and shapes that hold no voxel of the grid, and
frames of no active voxel, whose statistics are none rather than a min and max of 0."""

import pytest

from voxbake.cli.main import main
from conftest import refused


@pytest.mark.parametrize("suffix, what", [(".vdb", "grid 'density'"), (".exr", "EXR channel 'density'")])
def test_half_floats_refuse_a_field_below_their_normal_range(tmp_path, capsys, suffix, what):
    """--amplitude 1e-9 --half wrote a grid of zeros with exit 0 (values of about 8.8e-10)."""
    out = tmp_path / f"z{suffix}"
    refused(capsys, ["bake", "perlin", "--amplitude", "1e-9", "--half", "--res", "8", "-o", out],
            f"{what} holds values up to 8.8", "below the smallest normal half float (6.1e-05)")
    assert list(tmp_path.iterdir()) == []
    assert main(["bake", "perlin", "--amplitude", "1e-3", "--half", "--res", "8", "-o", str(out), "-q"]) == 0


@pytest.mark.parametrize("domain, words", [
    (["--sparse", "band", "--mesh", "torus"], "mesh torus: its band holds no voxel of the grid"),
    (["--sparse", "inside", "--mesh", "torus"], "mesh torus: its inside holds no voxel of the grid"),
    (["--shape", "torus"], "shape torus: the mesh and its band hold no voxel of the grid"),
])
def test_a_mesh_outside_the_bounds_is_refused(tmp_path, capsys, domain, words):
    """They wrote an empty file and reported "min 0 max 0" with exit 0."""
    refused(capsys, ["bake", "perlin", *domain, "--bounds", "5", "5", "5", "6", "6", "6", "--res", "8",
                     "-o", tmp_path / "t.vdb"], words, "bounds (5.0, 5.0, 5.0) to (6.0, 6.0, 6.0)")
    assert list(tmp_path.iterdir()) == []


def test_a_frame_of_no_active_voxel_has_no_statistics(tmp_path):
    from voxbake import NoiseSpec
    from voxbake.job.model import make_job
    from voxbake.job.run import run

    job = make_job(NoiseSpec(), str(tmp_path / "e.vdb"), mask="above", cutoff=5.0, resolution=8)
    frame = run(job).frames[0]
    assert frame.active_voxels == 0 and frame.min is None and frame.max is None
    assert (tmp_path / "e.vdb").is_file()
