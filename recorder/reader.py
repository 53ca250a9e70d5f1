"""The one entry point for reading episodes: open, validate, align on the 30 Hz grid.

``read_episode`` accepts complete and damaged files (``*.mcap`` and ``*.mcap.partial``). It
raises :class:`~core.errors.InputFileError` naming the file and the problem for a file that is
not MCAP, missing channels, a wrong schema, gaps, non-monotonic times, NaNs or a wrong rate.
Log times are wall-clock stamps (:mod:`recorder.clock`); ``time`` is simulation seconds from 0.
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path

import numpy as np
from mcap_ros2.decoder import DecoderFactory

from core.errors import InputFileError
from core.partial import PARTIAL_SUFFIX
from recorder.mcap_records import McapContents, read_contents
from recorder.metadata import FINAL_RECORD, START_RECORD, EpisodeHeader, EpisodeOutcome
from recorder.recorded_episode import RecordedEpisode, RecordedEvent
from recorder.ros2_types import SPEC_BY_TOPIC, TOPICS, Topic

SAMPLE_RATE = 30.0
"""Hz, the recorded sample rate."""
RATE_TOLERANCE = 0.05
GAP_FACTOR = 1.5
"""A step longer than this many sample periods is a gap."""
UNREAD_TOPICS = frozenset(
    t.value
    for t in (Topic.ROBOT_DESCRIPTION, Topic.TF_STATIC, Topic.TF, Topic.LEFT_INFO, Topic.WRIST_INFO)
)
"""For other tools (Foxglove, Rerun, ROS 2): their log times are checked, payloads not decoded."""


def _decode_all(
    path: Path, contents: McapContents, skip: frozenset[str] = frozenset()
) -> dict[str, list[tuple[int, object]]]:
    """Decoded messages per topic, in file order, as (log_time ns, message); topics in ``skip``
    keep their log times only (the payload is None)."""
    factory = DecoderFactory()
    decoders = {}
    by_topic: dict[str, list[tuple[int, object]]] = defaultdict(list)
    for message in contents.messages:
        channel = contents.channels.get(message.channel_id)
        if channel is None:
            raise InputFileError(path, f"message on unknown channel id {message.channel_id}")
        if channel.topic in skip:
            by_topic[channel.topic].append((message.log_time, None))
            continue
        if channel.message_encoding == "json":
            try:
                by_topic[channel.topic].append((message.log_time, json.loads(message.data)))
            except ValueError:
                raise InputFileError(path, f"bad JSON on {channel.topic}") from None
            continue
        decoder = decoders.get(channel.id)
        if decoder is None:
            decoder = factory.decoder_for(
                channel.message_encoding, contents.schemas.get(channel.schema_id)
            )
            if decoder is None:
                raise InputFileError(path, f"no decoder for {channel.topic}")
            decoders[channel.id] = decoder
        try:
            by_topic[channel.topic].append((message.log_time, decoder(message.data)))
        except Exception:  # noqa: BLE001 - a corrupt payload can fail in any way
            raise InputFileError(path, f"undecodable message on {channel.topic}") from None
    return by_topic


def _check_channels(path: Path, contents: McapContents) -> None:
    if contents.damage and not contents.channels:
        raise InputFileError(path, f"damaged before its first complete chunk ({contents.damage})")
    present = {c.topic: contents.schemas.get(c.schema_id) for c in contents.channels.values()}
    missing = [s.topic.value for s in TOPICS if s.required and s.topic.value not in present]
    if missing:
        raise InputFileError(path, f"missing channels: {', '.join(missing)}")
    for topic, schema in present.items():
        spec = SPEC_BY_TOPIC.get(topic)
        if spec is None:
            continue
        name = schema.name if schema is not None else "(none)"
        if name != spec.schema:
            raise InputFileError(path, f"channel {topic} has schema {name}, expected {spec.schema}")


def _grid(path: Path, by_topic, complete: bool, origin: int) -> np.ndarray:
    """The sample log times (ns): those of the joint states, checked for order, gaps, rate.
    ``origin`` (ns) is the log time of simulation time 0, for the messages."""
    for topic, items in by_topic.items():
        times = np.array([t for t, _ in items], dtype=np.int64)
        if len(times) > 1 and np.any(np.diff(times) <= 0):
            k = int(np.argmax(np.diff(times) <= 0)) + 1
            raise InputFileError(
                path, f"non-monotonic times on {topic} at t={(times[k] - origin) / 1e9:.3f} s"
            )
    grid = np.array([t for t, _ in by_topic[Topic.JOINT_STATES.value]], dtype=np.int64)
    if not complete:  # a cut file may end mid-sample: keep the samples every channel reached
        for spec in TOPICS:
            items = by_topic.get(spec.topic.value)
            if spec.per_sample and items:
                grid = grid[grid <= items[-1][0]]
    if len(grid) == 0:
        raise InputFileError(path, "no samples")
    if len(grid) > 1:
        steps = np.diff(grid) / 1e9
        period = 1.0 / SAMPLE_RATE
        if np.any(steps > GAP_FACTOR * period):
            k = int(np.argmax(steps > GAP_FACTOR * period))
            raise InputFileError(
                path,
                f"gap of {steps[k]:.3f} s at t={(grid[k] - origin) / 1e9:.3f} s on the sample grid",
            )
        rate = 1.0 / float(np.median(steps))
        if abs(rate - SAMPLE_RATE) > RATE_TOLERANCE * SAMPLE_RATE:
            raise InputFileError(path, f"sample rate {rate:.1f} Hz, expected {SAMPLE_RATE:g} Hz")
    return grid


def _aligned(path: Path, by_topic, topic: Topic, grid: np.ndarray, origin: int) -> list[object]:
    items = dict(by_topic.get(topic.value, []))
    missing = [t for t in grid if t not in items]
    if missing:
        raise InputFileError(
            path,
            f"{topic.value} has {len(grid) - len(missing)} of {len(grid)} samples "
            f"(first missing at t={(missing[0] - origin) / 1e9:.3f} s)",
        )
    return [items[t] for t in grid]


def _array(path: Path, topic: Topic, rows: list[list[float]], width: int) -> np.ndarray:
    try:
        out = np.array(rows, dtype=float).reshape(len(rows), width)
    except ValueError:
        raise InputFileError(path, f"{topic.value}: expected {width} values per sample") from None
    bad = ~np.isfinite(out)
    if bad.any():
        k = int(np.argmax(bad.any(axis=1)))
        raise InputFileError(path, f"NaN or infinite value in {topic.value} at sample {k}")
    return out


def _wrench_rows(msgs) -> list[list[float]]:
    return [
        [
            m.wrench.force.x,
            m.wrench.force.y,
            m.wrench.force.z,
            m.wrench.torque.x,
            m.wrench.torque.y,
            m.wrench.torque.z,
        ]
        for m in msgs
    ]


def _pose_rows(msgs) -> list[list[float]]:
    return [
        [
            m.pose.position.x,
            m.pose.position.y,
            m.pose.position.z,
            m.pose.orientation.x,
            m.pose.orientation.y,
            m.pose.orientation.z,
            m.pose.orientation.w,
        ]
        for m in msgs
    ]


def _origin(path: Path, record: dict[str, str] | None) -> int:
    """Log time (ns) of simulation time 0: the header's ``start_time_ns``; 0 in older files."""
    try:
        return int((record or {}).get("start_time_ns", "0"))
    except ValueError:
        raise InputFileError(path, "bad episode metadata (start_time_ns)") from None


def read_episode(path: str | Path, *, images: bool = True) -> RecordedEpisode:
    """Open, validate and align one episode file; ``images=False`` skips the JPEG payloads."""
    path = Path(path)
    contents = read_contents(path)
    start = contents.metadata.get(START_RECORD)
    final = contents.metadata.get(FINAL_RECORD)
    complete = (
        bool(final)
        and final.get("complete") == "true"
        and contents.has_footer
        and not contents.damage
        and not path.name.endswith(PARTIAL_SUFFIX)
    )
    _check_channels(path, contents)
    image_topics = frozenset({Topic.LEFT_IMAGE.value, Topic.WRIST_IMAGE.value})
    skip = UNREAD_TOPICS | (frozenset() if images else image_topics)
    by_topic = _decode_all(path, contents, skip)
    origin = _origin(path, final or start)
    grid = _grid(path, by_topic, complete, origin)
    leader = bool(by_topic.get(Topic.LEADER_JOINT_STATES.value))  # absent when a policy drives

    def rows(topic: Topic):
        return _aligned(path, by_topic, topic, grid, origin)

    js = rows(Topic.JOINT_STATES)
    cmd = _array(
        path, Topic.JOINT_COMMAND, [list(m.position) for m in rows(Topic.JOINT_COMMAND)], 8
    )
    progress = rows(Topic.PROGRESS)
    fields = dict(
        q=_array(path, Topic.JOINT_STATES, [list(m.position) for m in js], 9),
        qd=_array(path, Topic.JOINT_STATES, [list(m.velocity) for m in js], 9),
        tau=_array(path, Topic.JOINT_STATES, [list(m.effort) for m in js], 9),
        q_des=cmd[:, :7],
        gripper_command=cmd[:, 7],
        pose_desired=_array(path, Topic.POSE_DESIRED, _pose_rows(rows(Topic.POSE_DESIRED)), 7),
        pose_executed=_array(path, Topic.POSE_EXECUTED, _pose_rows(rows(Topic.POSE_EXECUTED)), 7),
        wrench_ext=_array(path, Topic.WRENCH_EXT, _wrench_rows(rows(Topic.WRENCH_EXT)), 6),
        tau_ext=_array(path, Topic.TORQUE_EXT, [list(m.effort) for m in rows(Topic.TORQUE_EXT)], 7),
        contact_wrench=_array(
            path, Topic.CONTACT_WRENCH, _wrench_rows(rows(Topic.CONTACT_WRENCH)), 6
        ),
        phase=[str(p.get("phase", "")) for p in progress],
        contact=np.array([bool(p.get("contact")) for p in progress]),
        loose=np.array([bool(p.get("loose")) for p in progress]),
        strict=np.array([bool(p.get("strict")) for p in progress]),
        cue=np.array([float(p.get("cue", 0.0)) for p in progress]),
    )
    if leader:
        ljs = rows(Topic.LEADER_JOINT_STATES)
        fields["leader_q"] = _array(
            path, Topic.LEADER_JOINT_STATES, [list(m.position) for m in ljs], 7
        )
        fields["leader_qd"] = _array(
            path, Topic.LEADER_JOINT_STATES, [list(m.velocity) for m in ljs], 7
        )
        fields["feedback_torque"] = _array(
            path, Topic.LEADER_FEEDBACK, [list(m.effort) for m in rows(Topic.LEADER_FEEDBACK)], 7
        )
        fields["hand_wrench"] = _array(
            path, Topic.LEADER_HAND_WRENCH, _wrench_rows(rows(Topic.LEADER_HAND_WRENCH)), 6
        )
    if by_topic.get(Topic.POLICY_COMMAND.value):  # shared control only
        for key, topic in (
            ("policy_command", Topic.POLICY_COMMAND),
            ("correction", Topic.OPERATOR_CORRECTION),
        ):
            fields[key] = _array(path, topic, [list(m.position) for m in rows(topic)], 8)
        fields["intervening"] = np.array([bool(p.get("intervening")) for p in progress])
    if by_topic.get(Topic.DISTURBANCE.value):  # disturbed demonstrations only
        vectors = rows(Topic.DISTURBANCE)
        fields["disturbance"] = _array(
            path, Topic.DISTURBANCE, [[m.vector.x, m.vector.y, m.vector.z] for m in vectors], 3
        )
        fields["disturbance_joints"] = _array(
            path,
            Topic.DISTURBANCE_JOINTS,
            [list(m.position) for m in rows(Topic.DISTURBANCE_JOINTS)],
            7,
        )
    if by_topic.get(Topic.OPERATOR_LABEL.value):  # shadow labels only
        labels = [list(m.position) for m in rows(Topic.OPERATOR_LABEL)]
        fields["label"] = _array(path, Topic.OPERATOR_LABEL, labels, 8)
    cameras: dict[str, list[bytes]] = {}
    if images:
        for topic, name in ((Topic.LEFT_IMAGE, "left"), (Topic.WRIST_IMAGE, "wrist")):
            if topic.value in by_topic:
                cameras[name] = [bytes(m.data) for m in rows(topic)]
    events = [
        RecordedEvent(
            float(e.get("time", (t - origin) / 1e9)),
            str(e.get("kind", "")),
            str(e.get("reason", "")),
        )
        for t, e in by_topic.get(Topic.EVENTS.value, [])
    ]
    try:
        header = EpisodeHeader.from_record(final or start) if (final or start) else None
        outcome = EpisodeOutcome.from_record(final) if complete else None
    except (KeyError, ValueError) as exc:
        raise InputFileError(path, f"bad episode metadata ({exc})") from None
    return RecordedEpisode(
        path=path,
        complete=complete,
        header=header,
        outcome=outcome,
        time=(grid - origin) / 1e9,
        images=cameras,
        events=events,
        **fields,
    )


def episode_files(
    paths: list[str | Path], *, include_partial: bool = True, require: bool = False
) -> list[Path]:
    """Expand files and folders into episode files (``*.mcap``, and ``*.mcap.partial``);
    with ``require``, a folder holding none is refused (one error naming it)."""
    out: list[Path] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            found = sorted(p.glob("*.mcap"))
            if include_partial:
                found += sorted(p.glob("*.mcap.partial"))
            if require and not found:
                kinds = "*.mcap or *.mcap.partial" if include_partial else "*.mcap"
                raise InputFileError(p, f"no episode files ({kinds}) in this folder")
            out += sorted(found)
        elif p.exists():
            out.append(p)
        else:
            raise InputFileError(p, "no such file or folder")
    return out
