"""Bake presets: TOML files naming a noise, its parameters, a grid and outputs.

    [noise]                 # any registry parameter (voxbake show / README table)
    noise = "perlin"
    fractal = "fbm"
    frequency = 4.0
    [grid]
    bounds_min = [-1, -1, -1]
    bounds_max = [1, 1, 1]
    resolution = 128        # or voxel_size = 0.02
    [output]
    files = ["out/perlin.vdb"]
    grid_name = "density"
    gradient = false        # also write the analytic gradient as a Vec3 grid "gradient"

Every key is checked: an unknown key, a wrong type or a value out of range is refused with the
file, the key and what is allowed.
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path
from typing import Any

from voxbake.baker.errors import ParameterError, VoxbakeError
from voxbake.baker.grid import Grid
from voxbake.baker.noise import NoiseSpec
from voxbake.baker.registry import NOISE_PARAMS_BY_NAME

GRID_KEYS = {"bounds_min": "three numbers", "bounds_max": "three numbers",
             "resolution": "an integer >= 1", "voxel_size": "a positive number"}
OUTPUT_KEYS = {"files": "a list of .vdb paths", "grid_name": "a string", "gradient": "true or false"}
SECTIONS = {"noise": NOISE_PARAMS_BY_NAME, "grid": GRID_KEYS, "output": OUTPUT_KEYS}


class PresetError(VoxbakeError):
    """A preset file that cannot be read or holds a bad key or value."""


@dataclasses.dataclass
class Preset:
    """A preset's content, with command-line overrides applied by `merged`."""

    noise: dict[str, Any]
    grid: dict[str, Any]
    output: dict[str, Any]
    source: str | None = None  # the preset file, None for parameters given directly

    def merged(self, noise: dict | None = None, grid: dict | None = None,
               output: dict | None = None) -> "Preset":
        g = dict(self.grid)
        if grid and ("resolution" in grid or "voxel_size" in grid):
            g.pop("resolution", None)  # an override of one replaces the other
            g.pop("voxel_size", None)
        g.update(grid or {})
        return Preset({**self.noise, **(noise or {})}, g, {**self.output, **(output or {})}, self.source)

    def noise_spec(self) -> NoiseSpec:
        try:
            return NoiseSpec.from_params(self.noise)
        except ParameterError as err:
            raise self._error("noise", err) from None

    def build_grid(self) -> Grid:
        missing = [k for k in ("bounds_min", "bounds_max") if k not in self.grid]
        if missing:
            raise self._error("grid", "needs " + " and ".join(missing)) if self.source else \
                ParameterError("give the bounds to bake: --bounds X0 Y0 Z0 X1 Y1 Z1")
        try:
            return Grid.from_bounds(self.grid["bounds_min"], self.grid["bounds_max"],
                                    resolution=self.grid.get("resolution"),
                                    voxel_size=self.grid.get("voxel_size"))
        except ParameterError as err:
            raise self._error("grid", err) from None


    def _error(self, section: str, err) -> VoxbakeError:
        if self.source is None:
            return err if isinstance(err, VoxbakeError) else ParameterError(str(err))
        return PresetError(f"{self.source}: [{section}] {err}")


def load_preset(path) -> Preset:
    """Read and check a preset file; raises PresetError naming the file and key."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as err:
        raise PresetError(f"{path}: cannot read preset ({err.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise PresetError(f"{path}: not valid TOML ({err})") from None
    for section, value in data.items():
        if section not in SECTIONS:
            raise PresetError(f"{path}: unknown section [{section}]; allowed: "
                              + ", ".join(f"[{s}]" for s in SECTIONS))
        if not isinstance(value, dict):
            raise PresetError(f"{path}: {section} must be a [{section}] table")
        for key in value:
            if key not in SECTIONS[section]:
                raise PresetError(f"{path}: unknown key {key!r} in [{section}]; allowed: "
                                  + ", ".join(SECTIONS[section]))
    noise = data.get("noise", {})
    for key, value in noise.items():  # range checks now, so the error names the file and key
        try:
            NOISE_PARAMS_BY_NAME[key].check(value)
        except ParameterError as err:
            raise PresetError(f"{path}: [noise] {err}") from None
    output = data.get("output", {})
    files = output.get("files", [])
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        raise PresetError(f"{path}: [output] files must be {OUTPUT_KEYS['files']}")
    if "grid_name" in output and not isinstance(output["grid_name"], str):
        raise PresetError(f"{path}: [output] grid_name must be a string")
    if "gradient" in output and not isinstance(output["gradient"], bool):
        raise PresetError(f"{path}: [output] gradient must be true or false")
    preset = Preset(dict(noise), dict(data.get("grid", {})), dict(output), str(path))
    if preset.grid:
        preset.build_grid()
    return preset
