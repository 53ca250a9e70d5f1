"""Fast CDR encoding of the messages written at every sample, whose layout never changes.

``mcap_ros2``'s dynamic serialiser walks the message definition for every message (about 25 us
for one ``TransformStamped``). A ``tf2_msgs/TFMessage`` with fixed frame names has fixed byte
offsets, so it is packed by one precompiled ``struct`` format, and so are the joint states,
poses, wrenches and the image headers; a ``CameraInfo`` changes only in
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


def _floats(values: Sequence[float]) -> list:
    """A list of the values; NumPy arrays through ``tolist`` (Python floats, fast)."""
    tolist = getattr(values, "tolist", None)
    return tolist() if tolist is not None else list(values)


class JointStateEncoder:
    """``sensor_msgs/msg/JointState`` with fixed ``frame`` and joint ``names``; one compiled
    ``struct`` per combination of position, velocity and effort lengths."""

    def __init__(self, frame: str, names: Sequence[str]) -> None:
        self._frame = frame
        self._names = tuple(names)
        self._structs: dict[tuple[int, int, int], tuple[struct.Struct, list]] = {}

    def _compile(self, sizes: tuple[int, int, int]) -> tuple[struct.Struct, list]:
        layout = _Layout()
        layout.int32()  # header.stamp.sec
        layout.uint32()  # header.stamp.nanosec
        frame = layout.string(self._frame)
        layout.uint32()  # name sequence length
        fixed: list = [len(frame), frame, len(self._names)]
        for name in self._names:
            data = layout.string(name)
            fixed += [len(data), data]
        for n in sizes:
            layout.uint32()  # sequence length; an empty sequence has no padding after it
            if n:
                layout.float64s(n)
        return layout.compile(), fixed

    def encode(
        self,
        log_time: int,
        position: Sequence[float] = (),
        velocity: Sequence[float] = (),
        effort: Sequence[float] = (),
    ) -> bytes:
        """The message stamped ``log_time`` (ns); values as float sequences (or 1-D arrays)."""
        values = [_floats(v) for v in (position, velocity, effort)]
        sizes = (len(values[0]), len(values[1]), len(values[2]))
        compiled = self._structs.get(sizes)
        if compiled is None:
            compiled = self._structs[sizes] = self._compile(sizes)
        packer, fixed = compiled
        args: list = [*divmod(log_time, NS), *fixed]
        for v in values:
            args.append(len(v))
            args += v
        return ENCAPSULATION + packer.pack(*args)


class StampedFloatsEncoder:
    """A message of a ``std_msgs/Header`` with a fixed frame and then ``n`` float64 fields:
    ``geometry_msgs/msg/PoseStamped`` (n = 7: x y z, qx qy qz qw) or ``WrenchStamped`` (6)."""

    def __init__(self, frame: str, n: int) -> None:
        layout = _Layout()
        layout.int32()
        layout.uint32()
        data = layout.string(frame)
        layout.float64s(n)
        self._fixed = (len(data), data)
        self._struct = layout.compile()

    def encode(self, log_time: int, *parts: Sequence[float]) -> bytes:
        """The message stamped ``log_time`` (ns) with the values of ``parts``, in order."""
        values = [v for part in parts for v in _floats(part)]
        return ENCAPSULATION + self._struct.pack(*divmod(log_time, NS), *self._fixed, *values)


class CompressedImageEncoder:
    """``sensor_msgs/msg/CompressedImage`` with a fixed frame and format: the header and the
    data length are packed, the image bytes appended as they are."""

    def __init__(self, frame: str, image_format: str) -> None:
        layout = _Layout()
        layout.int32()
        layout.uint32()
        frame_data = layout.string(frame)
        format_data = layout.string(image_format)
        layout.uint32()  # data length; uint8 elements need no alignment
        self._fixed = (len(frame_data), frame_data, len(format_data), format_data)
        self._struct = layout.compile()

    def encode(self, log_time: int, data: bytes) -> bytes:
        head = self._struct.pack(*divmod(log_time, NS), *self._fixed, len(data))
        return b"".join((ENCAPSULATION, head, data))


_STAMP = struct.Struct("<iI")


def restamp(template: bytes, log_time: int) -> bytes:
    """A serialised message whose first field is ``std_msgs/Header``, with a new stamp."""
    out = bytearray(template)
    _STAMP.pack_into(out, len(ENCAPSULATION), *divmod(log_time, NS))
    return bytes(out)
