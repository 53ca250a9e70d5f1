"""Stream a person's episode to Rerun while it runs, in ``vtb view``'s layout.

The entities are those :func:`viewer.rerun_log.log_episode` writes for a recording (cameras,
z force, desired against executed height, the offset, joints, the leader's feedback), logged
one sample at a time, plus the reflected force as a bar under the layout.
"""

from __future__ import annotations

import socket
import sys
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import quote

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from teleop.devices.sink import EpisodeSink
from viewer.blueprint import contact_blueprint
from viewer.display import FLUSH_TIMEOUT_S
from viewer.rerun_log import TIMELINE
from viewer.view import APPLICATION_ID

if TYPE_CHECKING:
    from teleop.devices.hand_drive import HandDriveSource
    from teleop.devices.replay import TimedInput
    from teleop.sample import Sample
    from teleop.session import Episode

GRPC_PORT = 9876
WEB_PORT = 9090
JPEG_QUALITY = 80
IMAGE_EVERY = 3
"""Samples between camera frames sent (10 Hz): the cameras are most of the stream's bytes, and a
viewer on a software rasterizer or a remote link falls behind at 30 Hz."""


class LiveMode(StrEnum):
    SPAWN = "spawn"
    """Start a local viewer, or attach to the one already running."""
    SERVE = "serve"
    """A gRPC server and the web viewer on localhost ports (headless or remote machines)."""
    NONE = "none"


@dataclass(frozen=True)
class ServeUrls:
    grpc: str
    """The gRPC address a native viewer connects to (``rerun URL``)."""
    web: str
    """The web viewer's page, already pointed at the gRPC server."""
    grpc_port: int = GRPC_PORT
    web_port: int = WEB_PORT

    def instructions(self) -> str:
        host = socket.gethostname()
        grpc_port, web_port = self.grpc_port, self.web_port
        return (
            f"live view: open {self.web}\n"
            f"  from a laptop, forward both ports first: "
            f"ssh -L {web_port}:localhost:{web_port} -L {grpc_port}:localhost:{grpc_port} "
            f"USER@{host}\n"
            f"  or a native viewer: rerun {self.grpc}"
        )


def live_blueprint(root: str) -> rrb.Blueprint:
    """``vtb view``'s blueprint for one episode, with the force bar under it."""
    layout = contact_blueprint([root])
    bar = rrb.BarChartView(name="reflected force (N)", origin=f"/{root}/feedback/force_bar")
    return rrb.Blueprint(
        rrb.Vertical(layout.root_container, bar, row_shares=[8, 1]), collapse_panels=True
    )


class LiveView(EpisodeSink):
    """Logs each sample into ``rec``; each episode under ``episodes/ID`` (a redo: ``ID_2``)."""

    def __init__(self, rec: rr.RecordingStream) -> None:
        self.rec = rec
        self.root = ""
        self._source: HandDriveSource | None = None
        self._attempts: dict[str, int] = {}
        self._n = 0
        self.lost = False
        """The viewer stopped taking the stream; nothing more is sent."""

    @staticmethod
    def open(
        mode: LiveMode,
        save: Path | None = None,
        grpc_port: int = GRPC_PORT,
        web_port: int = WEB_PORT,
    ) -> tuple[LiveView, ServeUrls | None]:
        """Start streaming: spawn or attach to the viewer on ``grpc_port``, or serve gRPC on it
        and the web viewer on ``web_port``; ``save`` writes an .rrd instead."""
        rec = rr.RecordingStream(APPLICATION_ID, recording_id="person")
        urls = None
        if save is not None:
            rec.save(save)
        elif mode is LiveMode.SPAWN:
            rec.spawn(port=grpc_port)
        elif mode is LiveMode.SERVE:
            grpc = rec.serve_grpc(grpc_port=grpc_port)
            rr.serve_web_viewer(web_port=web_port, open_browser=False, connect_to=grpc)
            web = f"http://localhost:{web_port}/?url={quote(grpc, safe='')}"
            urls = ServeUrls(grpc, web, grpc_port, web_port)
        return LiveView(rec), urls

    def begin(self, episode: Episode, source: HandDriveSource) -> None:
        name = f"{episode.task.name}_{episode.seed:06d}"
        n = self._attempts[name] = self._attempts.get(name, 0) + 1
        self.root = f"episodes/{name}" + (f"_{n}" if n > 1 else "")
        self._source, self._n = source, 0
        self.rec.send_blueprint(live_blueprint(self.root))
        text = f"# {name}\n\n- task: {episode.task.instruction}\n- operator: {source.device.name}"
        self.rec.log(
            f"{self.root}/metadata", rr.TextDocument(text, media_type="text/markdown"), static=True
        )

    def sample(self, sample: Sample, inputs: list[TimedInput]) -> None:
        if self.lost:
            return
        rec, root = self.rec, self.root
        rec.set_time(TIMELINE, duration=sample.time)
        z_d = float(sample.pose_desired.position[2])
        z_e = float(sample.pose_executed.position[2])
        rec.log(f"{root}/force/fz_est", rr.Scalars(float(sample.wrench_ext[2])))
        rec.log(f"{root}/force/fz_true", rr.Scalars(float(sample.contact_wrench[2])))
        rec.log(f"{root}/pose/z_desired", rr.Scalars(z_d))
        rec.log(f"{root}/pose/z_executed", rr.Scalars(z_e))
        rec.log(f"{root}/pose/z_offset", rr.Scalars(z_d - z_e))
        rec.log(f"{root}/joints/q", rr.Scalars(sample.q[:7]))
        rec.log(f"{root}/joints/tau_ext", rr.Scalars(sample.tau_ext))
        if sample.leader is not None:
            rec.log(f"{root}/leader/feedback_torque", rr.Scalars(sample.leader.feedback_torque))
        for which, pose in (("desired", sample.pose_desired), ("executed", sample.pose_executed)):
            rec.log(
                f"{root}/scene/tool_{which}",
                rr.Transform3D(translation=pose.position, quaternion=pose.quaternion),
            )
        self._n += 1
        if sample.images is not None and (self._n - 1) % IMAGE_EVERY == 0:
            for name, image in sample.images.items():
                rec.log(f"{root}/cameras/{name}", rr.Image(image).compress(JPEG_QUALITY))
        reflected = self._source.reflected_force if self._source is not None else 0.0
        rec.log(f"{root}/feedback/force_bar", rr.BarChart(np.array([reflected])))
        rec.log(f"{root}/feedback/reflected", rr.Scalars(reflected))

    def end(self, episode: Episode, keep: bool) -> None:
        result = episode.result
        assert result is not None
        verdict = "kept" if keep else "discarded"
        text = (
            f"{verdict}: strict={result.success_strict} loose={result.success_loose} "
            f"peak {result.peak_force:.1f} N"
        )
        self.rec.log(f"{self.root}/events", rr.TextLog(text, level="INFO" if keep else "WARN"))
        self._flush()

    def _flush(self) -> None:
        """Hand what was logged to the viewer, waiting at most ``FLUSH_TIMEOUT_S``; a viewer
        that does not take it is said once and streamed to no more."""
        if self.lost:
            return
        try:
            self.rec.flush(timeout_sec=FLUSH_TIMEOUT_S)
        except RuntimeError:  # rerun's "Flush timed out"
            self.lost = True
            self.rec.disconnect()
            print(
                f"live view: the viewer took nothing for {FLUSH_TIMEOUT_S:g} s; "
                "the session goes on without it",
                file=sys.stderr,
                flush=True,
            )

    def close(self) -> None:
        self._flush()
        if not self.lost:
            self.rec.disconnect()
