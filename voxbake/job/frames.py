"""Frame ranges ("1-48", "1-48x2", "12") and output names with a frame placeholder.

Placeholders: a run of '#' (`fire_####.vdb`: the frame zero-padded to the run's length, the
convention of Houdini's and Nuke's file dialogs) or Houdini's `$F` / `$F4` (`$F` unpadded,
`$F4` padded to 4). The written names end in the digits just before the extension
(`fire_0007.vdb`), which is what Blender's and Houdini's sequence loaders detect.
"""

from __future__ import annotations

import dataclasses
import re

from voxbake.errors import ParameterError

MAX_FRAMES = 100_000
_RANGE = re.compile(r"^\s*(-?\d+)\s*(?:-\s*(-?\d+)\s*(?:[x:]\s*(\d+))?)?\s*$")
_PLACEHOLDER = re.compile(r"#+|\$F(\d*)")


@dataclasses.dataclass(frozen=True)
class FrameRange:
    """Frames first, first + step, ..., up to last (inclusive)."""

    first: int
    last: int
    step: int = 1

    def numbers(self) -> range:
        return range(self.first, self.last + 1, self.step)

    def __len__(self) -> int:
        return len(self.numbers())  # a range's length: no list made, however long the range

    def __str__(self) -> str:
        if self.first == self.last:
            return str(self.first)
        return f"{self.first}-{self.last}" + (f"x{self.step}" if self.step != 1 else "")


def parse_frames(text) -> FrameRange:
    """"FIRST-LAST", "FIRST-LASTxSTEP" or one frame "N"; ParameterError otherwise."""
    m = _RANGE.match(str(text))
    if not m:
        raise ParameterError(f"frames = {text!r} is not a frame range: use FIRST-LAST (1-48), "
                             "FIRST-LASTxSTEP (1-48x2) or one frame (12)")
    first = int(m.group(1))
    last = int(m.group(2)) if m.group(2) is not None else first
    step = int(m.group(3)) if m.group(3) is not None else 1
    if first < 0:
        raise ParameterError(f"frames = {text!r}: frame numbers start at 0")
    if last < first:
        raise ParameterError(f"frames = {text!r}: the last frame comes before the first")
    if step < 1:
        raise ParameterError(f"frames = {text!r}: the step must be at least 1")
    frames = FrameRange(first, last, step)
    count = (last - first) // step + 1  # exact for any size (len() of a huge range overflows)
    if count > MAX_FRAMES:
        raise ParameterError(f"frames = {text!r} is {count:,} frames; at most {MAX_FRAMES:,}")
    return frames


def has_placeholder(path: str) -> bool:
    return _PLACEHOLDER.search(str(path)) is not None


def frame_path(pattern: str, frame: int | None) -> str:
    """`pattern` with its frame placeholders replaced by `frame` (unchanged for None)."""
    if frame is None:
        return str(pattern)

    def sub(m: re.Match) -> str:
        text = m.group(0)
        width = len(text) if text.startswith("#") else int(m.group(1) or 0)
        return f"{frame:0{width}d}"

    return _PLACEHOLDER.sub(sub, str(pattern))


def check_patterns(files, frames: FrameRange | None) -> None:
    """Several frames need a placeholder in every output name; a name without one would be
    overwritten by each frame in turn."""
    if frames is None or len(frames) == 1:
        return
    for f in files:
        if not has_placeholder(f):
            raise ParameterError(f"{f}: {len(frames)} frames need a frame placeholder in the name, "
                                 f"such as fire_####.vdb or fire_$F4.vdb")
