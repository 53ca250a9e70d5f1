"""Fast CDR encoding of the two messages written at every sample whose layout never changes.

``mcap_ros2``'s dynamic serialiser walks the message definition for every message (about 25 us
for one ``TransformStamped``). A ``tf2_msgs/TFMessage`` with fixed frame names has fixed byte
offsets, so it is packed by one precompiled ``struct`` format; a ``CameraInfo`` changes only in
its stamp, so it is serialised once and the stamp patched in. Both give the same bytes as the
dynamic serialiser (tested). CDR here is ROS 2's: a 4-byte little-endian encapsulation header,
then each primitive aligned to its size from the end of that header.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

ENCAPSULATION = b"\x00\x01\x00\x00"
"""CDR, little endian."""
NS = 1_000_000_000


class _Layout:
    """Builds a ``struct`` format for a CDR body, padding each field to its alignment."""

    def __init__(self) -> None:
        self.parts = ["<"]
        self.offset = 0

    def _put(self, code: str, size: int, align: int) -> None:
        pad = -self.offset % align
        if pad:
            self.parts.append(f"{pad}x")
        self.parts.append(code)
        self.offset += pad + size

    def uint32(self) -> None:
        self._put("I", 4, 4)

    def int32(self) -> None:
        self._put("i", 4, 4)

    def string(self, text: str) -> bytes:
        """A CDR string: uint32 length with the NUL, the bytes, the NUL; returns the bytes."""
        data = text.encode() + b"\x00"
        self.uint32()
        self._put(f"{len(data)}s", len(data), 1)
        return data

    def float64s(self, n: int) -> None:
        self._put(f"{n}d", 8 * n, 8)

    def compile(self) -> struct.Struct:
        return struct.Struct("".join(self.parts))


class TfMessageEncoder:
    """``tf2_msgs/msg/TFMessage`` for a fixed list of (parent, child) frames."""

    def __init__(self, frames: Sequence[tuple[str, str]]) -> None:
        layout = _Layout()
        layout.uint32()  # sequence length
        self._names: list[tuple[int, bytes, int, bytes]] = []
        for parent, child in frames:
            layout.int32()  # header.stamp.sec
            layout.uint32()  # header.stamp.nanosec
            p = layout.string(parent)
            c = layout.string(child)
            layout.float64s(7)  # translation x y z, rotation x y z w
            self._names.append((len(p), p, len(c), c))
        self._struct = layout.compile()
        self.frames = tuple(frames)

    def encode(self, log_time: int, transforms: Sequence[Sequence[float]]) -> bytes:
        """``transforms``: one (tx, ty, tz, qx, qy, qz, qw) per frame pair, m and x y z w."""
        if len(transforms) != len(self._names):
            raise ValueError(f"expected {len(self._names)} transforms, got {len(transforms)}")
        sec, nanosec = divmod(log_time, NS)
        args: list = [len(self._names)]
        for (lp, p, lc, c), values in zip(self._names, transforms, strict=True):
            args += (sec, nanosec, lp, p, lc, c, *values)
        return ENCAPSULATION + self._struct.pack(*args)


_STAMP = struct.Struct("<iI")


def restamp(template: bytes, log_time: int) -> bytes:
    """A serialised message whose first field is ``std_msgs/Header``, with a new stamp."""
    out = bytearray(template)
    _STAMP.pack_into(out, len(ENCAPSULATION), *divmod(log_time, NS))
    return bytes(out)
