"""Crash-safe MCAP writer of one episode.

The file is written as ``NAME.mcap.partial`` and renamed to ``NAME.mcap`` only by
:meth:`EpisodeWriter.finish`, after the final ``episode`` metadata and the MCAP footer: a file
that did not finish is never mistaken for a complete one. Every ``flush_period`` seconds of
episode time the open chunk is closed and Python's buffer handed to the OS, so a process killed
at any moment (even by SIGKILL) leaves everything up to about one second before the kill.
Given the episode's :class:`~recorder.scene_frames.SceneFrames`, it also writes the robot
description and static transforms once, and ``/tf`` and the camera infos at every sample.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO, Any

from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from mcap_ros2._dynamic import serialize_dynamic

from core.errors import OutputExistsError
from core.partial import PARTIAL_SUFFIX, partial_path
from recorder.cdr_templates import TfMessageEncoder, restamp
from recorder.clock import log_time_ns
from recorder.messages import stamp
from recorder.metadata import FINAL_RECORD, START_RECORD, EpisodeHeader, EpisodeOutcome
from recorder.ros2_types import (
    CAMERA_TOPICS,
    DISTURBANCE_TOPICS,
    EVENT_JSON_SCHEMA,
    EVENT_SCHEMA_NAME,
    JSON_SCHEMA_NAME,
    MSGDEFS,
    PROGRESS_JSON_SCHEMA,
    SPEC_BY_TOPIC,
    TOPICS,
    Ros2Type,
    Topic,
    TopicSpec,
)
from recorder.sample_encoder import SampleEncoder
from recorder.scene_frames import SceneFrames, Transform
from teleop.sample import Sample

LIBRARY = "vt-bridge-studio recorder"
SCENE_TOPICS = frozenset(
    {Topic.ROBOT_DESCRIPTION, Topic.TF_STATIC, Topic.TF, Topic.LEFT_INFO, Topic.WRIST_INFO}
)
"""Written only when the writer is given the scene's frames."""


class LeftoverPartialError(OutputExistsError):
    """A ``NAME.mcap.partial`` left by an interrupted recording blocks a new one: the message
    says how to rescue or remove it."""

    def __init__(self, partial: Path) -> None:
        super().__init__(partial)
        rescued = partial.with_name(partial.name.removesuffix(".mcap" + PARTIAL_SUFFIX))
        self.args = (
            f"{partial}: left by an interrupted recording; keep what it holds with "
            f"`vtb recover {partial} -o {rescued}.recovered.mcap` and then remove it, "
            "or just remove it, before recording this episode again",
        )


class EpisodeWriter:
    """Context manager: ``write`` samples, then ``finish`` with the outcome (safe twice).

    Leaving the context without ``finish`` (an exception) closes the partial file as it is.
    """

    def __init__(
        self,
        path: str | Path,
        header: EpisodeHeader,
        *,
        scene: SceneFrames | None = None,
        flush_period: float = 1.0,
        jpeg_quality: int = 90,
    ) -> None:
        self.path = Path(path)
        self.partial = partial_path(self.path)
        if self.path.exists():
            raise OutputExistsError(self.path)
        if self.partial.exists():
            raise LeftoverPartialError(self.partial)
        self.header = header
        self.flush_period = flush_period
        self.jpeg_quality = jpeg_quality
        self.bytes_written = 0
        self._next_flush = flush_period
        self._file: IO[bytes] | None = open(self.partial, "xb")  # noqa: SIM115 - closed in finish
        self._mcap = McapWriter(
            self._file, chunk_size=4 * 1024 * 1024, compression=CompressionType.ZSTD
        )
        self._mcap.start(profile="ros2", library=LIBRARY)
        self._channels: dict[Topic, int] = {}
        self._encoders: dict[Topic, Any] = {}
        self._sample_encoder = SampleEncoder()  # per-sample CDR, without the dynamic serialiser
        self._schema_ids: dict[str, int] = {}
        for spec in TOPICS:
            if scene is None and spec.topic in SCENE_TOPICS:
                continue
            if not spec.lazy:  # lazy ones with their first message (see TopicSpec.lazy)
                self._register(spec)
        self._mcap.add_metadata(START_RECORD, header.to_record())
        self._scene = scene
        if scene is not None:
            self._start_scene(scene)
        self._mcap.flush()

    def _register(self, spec: TopicSpec) -> None:
        if spec.schema not in self._schema_ids:
            self._schema_ids[spec.schema] = self._register_schema(spec.schema)
        ros = spec.schema in set(Ros2Type)
        disturbed = spec.topic in DISTURBANCE_TOPICS
        self._channels[spec.topic] = self._mcap.register_channel(
            topic=spec.topic.value,
            message_encoding=MessageEncoding.CDR if ros else MessageEncoding.JSON,
            schema_id=self._schema_ids[spec.schema],
            metadata={"spec": self.header.disturbance} if disturbed else {},
        )
        if ros:
            self._encoders[spec.topic] = self._encoder(spec.schema)

    def _start_scene(self, scene: SceneFrames) -> None:
        """The latched topics at the start, and the per-sample encoders."""
        start = self.header.start_time_ns
        self._add(Topic.ROBOT_DESCRIPTION, {"data": scene.description}, start)
        self._add(Topic.TF_STATIC, self._tf_message(scene.static, start), start)
        self._tf = TfMessageEncoder(scene.dynamic_frames)
        info = self._encoder(Ros2Type.CAMERA_INFO)
        self._info_templates = {
            name: info(camera.camera_info(stamp(0))) for name, camera in scene.cameras.items()
        }

    @staticmethod
    def _tf_message(transforms: tuple[Transform, ...], log_time: int) -> dict:
        def one(t: Transform) -> dict:
            x, y, z = t.translation
            qx, qy, qz, qw = t.rotation
            return {
                "header": {"stamp": stamp(log_time), "frame_id": t.parent},
                "child_frame_id": t.child,
                "transform": {
                    "translation": {"x": x, "y": y, "z": z},
                    "rotation": {"x": qx, "y": qy, "z": qz, "w": qw},
                },
            }

        return {"transforms": [one(t) for t in transforms]}

    def _register_schema(self, name: str) -> int:
        if name == JSON_SCHEMA_NAME:
            return self._mcap.register_schema(
                name, SchemaEncoding.JSONSchema, PROGRESS_JSON_SCHEMA.encode()
            )
        if name == EVENT_SCHEMA_NAME:
            return self._mcap.register_schema(
                name, SchemaEncoding.JSONSchema, EVENT_JSON_SCHEMA.encode()
            )
        return self._mcap.register_schema(
            name, SchemaEncoding.ROS2, MSGDEFS[Ros2Type(name)].encode()
        )

    _encoder_cache: dict[str, Any] = {}

    @classmethod
    def _encoder(cls, name: str) -> Any:
        if name not in cls._encoder_cache:
            cls._encoder_cache[name] = serialize_dynamic(name, MSGDEFS[Ros2Type(name)])[name]
        return cls._encoder_cache[name]

    def __enter__(self) -> EpisodeWriter:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is not None:
            self.abort()

    def _add(self, topic: Topic, payload: Any, log_time: int) -> None:
        """``payload``: bytes as they are (JSON, or CDR already), or a dict to serialise."""
        if topic not in self._channels:
            self._register(SPEC_BY_TOPIC[topic.value])
        data = payload if isinstance(payload, bytes) else self._encoders[topic](payload)
        self.bytes_written += len(data)
        self._mcap.add_message(
            self._channels[topic], log_time=log_time, publish_time=log_time, data=data, sequence=0
        )

    def write(self, sample: Sample) -> None:
        """Write every channel of one sample at one log time (start + simulation time, ns)."""
        if self._file is None:
            raise RuntimeError(f"{self.path}: writer is closed")
        log_time = log_time_ns(self.header.start_time_ns, sample.time)
        for topic, payload in self._sample_encoder.encode(sample, log_time, self.jpeg_quality):
            self._add(topic, payload, log_time)
        if self._scene is not None:
            moving = [t.values() for t in self._scene.dynamic(sample.q)]
            self._add(Topic.TF, self._tf.encode(log_time, moving), log_time)
            for name in sample.images or {}:
                info_topic = CAMERA_TOPICS[name][1]
                self._add(info_topic, restamp(self._info_templates[name], log_time), log_time)
        if sample.time >= self._next_flush:
            self._mcap.flush()
            self._next_flush += self.flush_period

    def event(self, time: float, kind: str, reason: str) -> None:
        """Record a discrete event (the safety reflex) and flush it at once."""
        payload = json.dumps({"kind": kind, "time": time, "reason": reason}).encode()
        self._add(Topic.EVENTS, payload, log_time_ns(self.header.start_time_ns, time))
        self._mcap.flush()

    def finish(self, outcome: EpisodeOutcome) -> Path:
        """Write the outcome and the footer, then move the file to its final name."""
        if self._file is None:
            return self.path
        record = {**self.header.to_record(), **outcome.to_record(), "complete": "true"}
        self._mcap.flush()  # all data before the final record: a cut cannot keep it without them
        self._mcap.add_metadata(FINAL_RECORD, record)
        self._mcap.finish()
        self._file.close()
        self._file = None
        self.partial.rename(self.path)
        return self.path

    def abort(self) -> None:
        """Close the partial file as it is; it stays marked incomplete by its name."""
        if self._file is None:
            return
        try:
            self._mcap.flush()
        finally:
            self._file.close()
            self._file = None
