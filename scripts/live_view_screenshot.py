"""Screenshot of the live view as Rerun's web viewer shows it, taken headless with Chromium.

Replays a person's recording, paced to the wall clock as the person drove it, through
``vtb teleop``'s ``--view serve`` path (gRPC server and web viewer on localhost ports), opens the
printed URL in headless Chromium over the DevTools protocol while the episode streams, and
saves a PNG ``--at`` seconds into the episode.

Run: ``uv run python scripts/live_view_screenshot.py RECORDING.mcap OUT.png``.
"""

from __future__ import annotations

import argparse
import base64
import json
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
    # A headless page counts as hidden: without these its timers and frames are throttled
    # and the viewer falls minutes behind the stream.
    "--disable-renderer-backgrounding",
    "--disable-background-timer-throttling",
    "--disable-backgrounding-occluded-windows",
]
DEVTOOLS_PORT = 9333


def _page_socket(port: int, timeout: float = 20.0) -> str:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list") as r:
                pages = [p for p in json.load(r) if p.get("type") == "page"]
            if pages:
                return pages[0]["webSocketDebuggerUrl"]
        except OSError:
            pass
        time.sleep(0.2)
    raise RuntimeError("Chromium's DevTools endpoint never came up")


def shoot(url: str, out: Path, when: float, size: tuple[int, int]) -> None:
    """Open ``url`` now and save a PNG at ``when`` (``time.monotonic``)."""
    from websockets.sync.client import connect

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("live_view_screenshot.py: chromium is not installed")
    with tempfile.TemporaryDirectory(ignore_cleanup_errors=True) as profile:
        browser = subprocess.Popen(
            [
                chromium,
                *CHROMIUM_FLAGS,
                f"--user-data-dir={profile}",
                f"--remote-debugging-port={DEVTOOLS_PORT}",
                f"--window-size={size[0]},{size[1]}",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            with connect(_page_socket(DEVTOOLS_PORT), max_size=64 * 2**20) as ws:
                ids = iter(range(1, 1000))

                def call(method: str, **params: object) -> dict:
                    n = next(ids)
                    ws.send(json.dumps({"id": n, "method": method, "params": params}))
                    while True:
                        reply = json.loads(ws.recv())
                        if reply.get("id") == n:
                            return reply.get("result", {})

                call("Page.enable")
                call("Page.navigate", url=url)
                time.sleep(max(when - time.monotonic(), 0.0))  # wasm loads, connects, draws
                shot = call("Page.captureScreenshot", format="png")
                out.write_bytes(base64.b64decode(shot["data"]))
        finally:
            browser.terminate()
            browser.wait(timeout=10)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("recording", type=Path, help="a person's recording (.mcap)")
    parser.add_argument("out", type=Path, help="PNG to write")
    parser.add_argument("--at", type=float, default=28.0, help="s into the episode to shoot")
    args = parser.parse_args()
    if not args.recording.is_file():
        print(f"live_view_screenshot.py: {args.recording}: no such file", file=sys.stderr)
        return 2
    import teleop  # noqa: F401  (headless GL before mujoco)
    from teleop.config import TeleopConfig
    from teleop.devices.pacer import WallClockPacer
    from teleop.devices.person_session import run_person
    from teleop.devices.replay import ReplayDevice, load_recording
    from viewer.live_stream import LiveMode, LiveView

    recorded = load_recording(args.recording)
    live, urls = LiveView.open(LiveMode.SERVE)
    assert urls is not None and recorded.task is not None and recorded.seed is not None
    print(urls.instructions(), flush=True)
    config = TeleopConfig(max_duration=120.0)
    device = ReplayDevice(recorded)
    session = threading.Thread(
        target=run_person,
        args=(recorded.task, recorded.seed, device, config, [live]),
        kwargs={"pacer": WallClockPacer()},
        daemon=True,
    )
    start = time.monotonic()
    session.start()
    shoot(urls.web, args.out, start + args.at, (1600, 1000))
    print(f"wrote {args.out}")
    session.join()
    live.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
