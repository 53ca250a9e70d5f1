"""The ROS 2 scene topics: robot description, TF, camera infos; checked with the ROS 2 decoder,
against MuJoCo's own kinematics and renderer, and through Rerun's MCAP importer."""

import math
import os
import subprocess
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path

import mujoco
import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2._dynamic import serialize_dynamic
from mcap_ros2.decoder import DecoderFactory
from rerun.chunk import RrdReader

from recorder.cdr_templates import TfMessageEncoder, restamp
from recorder.messages import stamp
from recorder.record import scene_of
from recorder.ros2_types import MSGDEFS, Ros2Type, Topic, optical_frame
from recorder.scene_frames import Transform, qmul, rotate
from teleop.config import CameraConfig, TeleopConfig
from teleop.robot.panda_model import panda_description_dir
from teleop.session import Episode

from .helpers import record_short

ROOT = Path(__file__).parents[2]
ARM_LINKS = [f"panda_link{i}" for i in range(1, 8)]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> tuple[Path, list]:
    path = tmp_path_factory.mktemp("scene") / "insert_plug_000003.mcap"  # a tool with a body
    return path, record_short(path, task="insert_plug", seed=3)


def _decoded(path: Path) -> dict[str, list]:
    out: dict[str, list] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        ros = [t.value for t in Topic if t not in (Topic.PROGRESS, Topic.EVENTS)]  # not JSON
        for _, channel, message, decoded in reader.iter_decoded_messages(topics=ros):
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out


def _serialise(kind: Ros2Type, message: dict) -> bytes:
    return serialize_dynamic(kind.value, MSGDEFS[kind])[kind.value](message)


def test_fast_encodings_equal_the_dynamic_serialiser() -> None:
    rng = np.random.default_rng(0)
    frames = [("panda_link0", "a"), ("ab", "abcd"), ("panda_hand", "wrist_camera_optical_frame")]
    values = rng.normal(size=(3, 7))
    log_time = 1_750_000_123_456_789_012
    reference = {
        "transforms": [
            {
                "header": {"stamp": stamp(log_time), "frame_id": parent},
                "child_frame_id": child,
                "transform": {
                    "translation": dict(zip("xyz", v[:3], strict=True)),
                    "rotation": dict(zip("xyzw", v[3:], strict=True)),
                },
            }
            for (parent, child), v in zip(frames, values, strict=True)
        ]
    }
    fast = TfMessageEncoder(frames).encode(log_time, values.tolist())
    assert fast == _serialise(Ros2Type.TF_MESSAGE, reference)
    with Episode("pump_bottle", 0, render=False) as episode:
        camera = scene_of(episode).cameras["wrist"]
    template = _serialise(Ros2Type.CAMERA_INFO, camera.camera_info(stamp(0)))
    assert restamp(template, log_time) == _serialise(
        Ros2Type.CAMERA_INFO, camera.camera_info(stamp(log_time))
    )


def test_topics_types_frames_and_counts(recorded) -> None:
    path, samples = recorded
    topics = _decoded(path)
    start = topics[Topic.JOINT_STATES.value][0][0]
    ((t_urdf, urdf),) = topics[Topic.ROBOT_DESCRIPTION.value]
    ((t_static, static),) = topics[Topic.TF_STATIC.value]
    assert t_urdf == t_static == start
    robot = ET.fromstring(urdf.data)
    tool = [j for j in robot.findall("joint") if j.find("child").get("link") == "tool"]
    assert len(tool) == 1 and tool[0].find("parent").get("link") == "panda_hand"
    assert robot.find("link[@name='tool']/visual/geometry/box") is not None  # the plug's body
    edges = {(t.header.frame_id, t.child_frame_id) for t in static.transforms}
    assert ("panda_link0", optical_frame("left")) in edges
    assert ("panda_link0", "socket") in edges and ("panda_hand", "tool") in edges
    socket = next(t for t in static.transforms if t.child_frame_id == "socket")
    header = read_header(path)
    assert socket.transform.translation.x == header.visible["socket_x"]
    assert socket.transform.translation.z == 0.0  # the visible placement only: no hidden height
    tf = topics[Topic.TF.value]
    assert len(tf) == len(samples)
    for log_time, message in tf:
        assert len(message.transforms) == 10
        assert {
            t.header.stamp.sec * 10**9 + t.header.stamp.nanosec for t in message.transforms
        } == {log_time}
    moving = {(t.header.frame_id, t.child_frame_id) for t in tf[0][1].transforms}
    assert ("panda_link6", "panda_link7") in moving and ("panda_hand", "panda_leftfinger") in moving
    assert ("panda_hand", optical_frame("wrist")) in moving
    tree = edges | moving
    children = Counter(child for _, child in tree)
    assert max(children.values()) == 1  # a tree: every frame has one parent
    for camera, fovy in (("left", 55.0), ("wrist", 75.0)):
        images = topics[f"/camera/{camera}/image/compressed"]
        infos = topics[f"/camera/{camera}/camera_info"]
        assert [t for t, _ in infos] == [t for t, _ in images] and len(infos) == len(samples)
        info = infos[0][1]
        assert info.header.frame_id == images[0][1].header.frame_id == optical_frame(camera)
        assert (info.width, info.height) == (64, 48)
        assert math.isclose(info.k[4], 24.0 / math.tan(math.radians(fovy) / 2.0))
        assert info.k[0] == info.k[4] and (info.k[2], info.k[5]) == (31.5, 23.5)


def read_header(path: Path):
    from recorder.reader import read_episode

    return read_episode(path, images=False).header


def _chain(transforms: list[Transform], frame: str) -> tuple[np.ndarray, tuple]:
    """Pose of ``frame`` in panda_link0 by composing the tree's edges."""
    by_child = {t.child: t for t in transforms}
    pos, rot = np.zeros(3), (0.0, 0.0, 0.0, 1.0)
    while frame != "panda_link0":
        edge = by_child[frame]
        pos = np.array(edge.translation) + np.array(rotate(edge.rotation, tuple(pos)))
        rot = qmul(edge.rotation, rot)
        frame = edge.parent
    return pos, rot


def _same_rotation(a: tuple, b: tuple) -> bool:
    return abs(abs(float(np.dot(a, b))) - 1.0) < 1e-9


def test_tf_tree_places_links_tool_and_cameras_where_mujoco_has_them() -> None:
    rng = np.random.default_rng(1)
    with Episode("clean_whiteboard", 2, render=False) as episode:
        scene = scene_of(episode)
        model, data = episode.model, mujoco.MjData(episode.model)
        q = np.concatenate([rng.uniform(-1.5, 1.5, 7), [0.012, 0.031]])
        data.qpos[:9] = q
        mujoco.mj_forward(model, data)
        tree = [*scene.static, *scene.dynamic(q)]
        for link in [*ARM_LINKS, "panda_hand", "panda_leftfinger", "panda_rightfinger"]:
            pos, rot = _chain(tree, link)
            body = model.body(link).id
            assert np.allclose(pos, data.xpos[body], atol=1e-9), link
            w, x, y, z = data.xquat[body]
            assert _same_rotation(rot, (x, y, z, w)), link
        pos, _ = _chain(tree, "tool")
        assert np.allclose(pos, data.site("tool").xpos, atol=1e-9)
        for camera in ("left", "wrist"):
            pos, rot = _chain(tree, optical_frame(camera))
            cam = model.camera(camera).id
            assert np.allclose(pos, data.cam_xpos[cam], atol=1e-9), camera
            mat = np.zeros(9)
            mujoco.mju_quat2Mat(mat, np.array([rot[3], *rot[:3]]))
            optical = mat.reshape(3, 3)
            mujoco_cam = data.cam_xmat[cam].reshape(3, 3)  # columns: right, up, backwards
            assert np.allclose(optical, mujoco_cam @ np.diag([1.0, -1.0, -1.0]), atol=1e-9)


def test_camera_info_projects_where_mujoco_renders() -> None:
    """A small sphere placed off-centre in each camera's optical frame is rendered where K and
    the TF say: x right, y down, z forward, principal point in the pixel-centre convention."""
    config = TeleopConfig(camera=CameraConfig(width=160, height=120))
    with Episode("pump_bottle", 0, config, render=False) as episode:
        scene = scene_of(episode)
        q = episode.follower.data.qpos[:9].copy()
    spec = episode_spec("pump_bottle", 0)
    marker = spec.worldbody.add_body(name="marker", mocap=True)
    marker.add_geom(name="marker", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.02, 0, 0])
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:9] = q
    renderer = mujoco.Renderer(model, 120, 160)
    renderer.enable_segmentation_rendering()
    tree = [*scene.static, *scene.dynamic(q)]
    try:
        for camera, point in (("left", (0.05, -0.03, 0.6)), ("wrist", (0.03, 0.02, 0.25))):
            pos, rot = _chain(tree, optical_frame(camera))
            data.mocap_pos[0] = pos + np.array(rotate(rot, point))
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera)
            seg = renderer.render()
            rows, cols = np.nonzero(seg[:, :, 0] == model.geom("marker").id)
            assert len(rows) > 10, camera
            k = scene.cameras[camera].k()
            u = k[0] * point[0] / point[2] + k[2]
            v = k[4] * point[1] / point[2] + k[5]
            assert abs(cols.mean() - u) < 0.3 and abs(rows.mean() - v) < 0.3, (camera, u, v)
            assert u > k[2] and (v < k[5]) == (point[1] < 0)  # right is +x, down is +y
    finally:
        renderer.close()


def episode_spec(task: str, seed: int) -> mujoco.MjSpec:
    """The spec an Episode compiles, to add a marker to it."""
    from teleop.scene import scene_spec
    from teleop.session import episode_rngs
    from teleop.tasks.registry import TASKS

    t = TASKS.create(task)
    spec = scene_spec(t.tool)
    t.build(spec, t.sample(episode_rngs(seed)[0]))
    return spec


def test_rerun_importer_places_the_robot_and_the_cameras(recorded, tmp_path) -> None:
    path, samples = recorded
    rrd = tmp_path / "imported.rrd"
    share = panda_description_dir().parents[2]  # where package://example-robot-data resolves
    done = subprocess.run(
        [str(ROOT / ".venv/bin/rerun"), "mcap", "convert", str(path), "-o", str(rrd)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "ROS_PACKAGE_PATH": str(share)},
    )
    assert done.returncode == 0, done.stderr
    columns: dict[str, dict[str, list]] = {}
    for chunk in RrdReader(rrd).stream():
        batch = chunk.to_record_batch()
        entry = columns.setdefault(chunk.entity_path, {})
        for name in batch.schema.names:
            entry.setdefault(name, []).extend(v for v in batch.column(name).to_pylist() if v)
    children = {c for row in columns["/tf"]["Transform3D:child_frame"] for c in row}
    assert set(ARM_LINKS) | {optical_frame("wrist")} <= children
    parents = {c for row in columns["/tf_static"]["Transform3D:parent_frame"] for c in row}
    assert "panda_link0" in parents
    mesh = columns["/panda/collision_geometries/mesh/panda_link3/collision_0"]  # the URDF's
    assert mesh["Asset3D:media_type"][0] == ["model/stl"]
    assert mesh["CoordinateFrame:frame"][0] == ["panda_link3"]
    info = columns["/camera/left/camera_info"]
    assert info["Pinhole:parent_frame"][0] == [optical_frame("left")]
    k = np.array(info["Pinhole:image_from_camera"][0][0]).reshape(3, 3).T  # column-major
    assert np.allclose(k[:, 2], [31.5, 23.5, 1.0]) and k[0, 0] > 40
    image_frames = columns["/camera/left/image/compressed"]["CoordinateFrame:frame"]
    assert image_frames[0] == info["Pinhole:child_frame"][0]  # the image sits on the pinhole
    assert len(columns["/camera/left/image/compressed"]["EncodedImage:blob"]) == len(samples)
