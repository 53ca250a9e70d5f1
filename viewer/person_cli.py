"""``vtb teleop --device DEVICE``: a person drives the leader, recorded and viewed live.

The flags join ``vtb teleop`` (teleop's own parser); the command lives here, above the
recorder and the viewer it wires to teleop's session through callbacks.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from core.errors import (
    ConfigError,
    OutputExistsError,
    require_output_folder,
    require_positive,
    require_seed,
)
from core.flags import refuse_given
from teleop.devices.input_records import InputFileKind, ends_episode
from teleop.devices.keymap import key_map_text
from teleop.devices.open_device import SPEC_HELP, DeviceKind, DeviceSpec
from teleop.tasks.registry import TASKS
from viewer.display import require_display

if TYPE_CHECKING:
    from teleop.config import TeleopConfig
    from teleop.devices.base import InputDevice

# Rerun, MCAP, MuJoCo and the device libraries load inside the command, after the flags are
# checked: building the parser imports none of them.

PERSON_FLAGS = ("record", "view", "max_duration", "calibrate")
"""Destinations of the flags that only a person's session reads."""
SCRIPTED_FLAGS = ("render",)
"""Destinations of the scripted run's flags that a person's session does not read."""

GAMEPAD_HELP = (
    "gamepad (mapping files in teleop/devices/mappings/; --calibrate prints what each axis and "
    "button does): left stick moves the hand in x/y, right stick up/down moves it in z and "
    "left/right twists it, the right trigger grips; A/cross keeps, B/circle discards, "
    "Start/Options stops; LB/RB move up/down."
)


def _cmd_person(args: argparse.Namespace) -> int:
    spec = DeviceSpec.parse(args.device)
    TASKS.require(args.task)
    require_seed("--seed", args.seed)
    require_positive("--episodes", args.episodes)
    require_positive("--max-duration", args.max_duration)
    if args.view == "spawn":
        require_display("--view spawn", "--view serve (the web viewer) or --view none")
    out = Path(args.record) if args.record else None
    if out is not None:
        require_output_folder("--record", out)
    if args.calibrate:
        if spec.kind is not DeviceKind.GAMEPAD:
            raise ConfigError("--calibrate is for --device gamepad")
        from teleop.devices.gamepad import calibrate

        calibrate()
        return 0
    from teleop.cli import parse_size
    from teleop.config import CameraConfig, TeleopConfig

    width, height = parse_size(args.camera_size)
    config = TeleopConfig(
        camera=CameraConfig(width=width, height=height), max_duration=args.max_duration
    )
    device = spec.open()  # a missing library or device: one line, before any work
    task, seed = args.task, args.seed
    recorded = getattr(device, "recorded", None)
    if recorded is not None and not ends_episode(recorded.records):
        print(
            f"{spec.path}: no keep, discard or stop event, so the episode runs to "
            f"--max-duration ({args.max_duration:g} s) and is kept",
            flush=True,
        )
    if recorded is not None:
        refuse_given(
            args, ("episodes",), f"with --device {args.device}: a replay drives one episode"
        )
    if recorded is not None and recorded.kind is InputFileKind.RECORDING:
        refuse_given(
            args, ("task", "seed"), f"with --device {args.device}: the recording fixes them"
        )
    if recorded is not None and recorded.seed is not None:
        task, seed = recorded.task or task, recorded.seed  # a replay drives its own episode
    if out is not None:
        from recorder.record import episode_id
        from recorder.writer import LeftoverPartialError, partial_path

        first = out / f"{episode_id(task, seed)}.mcap"
        if first.exists():
            device.close()
            raise OutputExistsError(first)
        if partial_path(first).exists():
            device.close()
            raise LeftoverPartialError(partial_path(first))
    return _run(args, device, task, seed, config, out)


def _run(
    args: argparse.Namespace,
    device: InputDevice,
    task: str,
    seed: int,
    config: TeleopConfig,
    out: Path | None,
) -> int:
    """Run the person's session with the sinks the flags ask for; the device is closed after."""
    from teleop.cli import describe
    from teleop.devices.pacer import WallClockPacer
    from teleop.devices.person_session import EpisodeReport, run_person
    from teleop.devices.status_line import StatusLine
    from viewer.live_stream import LiveMode, LiveView

    sinks: list = []
    live = None
    mode = LiveMode(args.view)
    try:
        if device.name == DeviceKind.KEYBOARD.value:
            print(key_map_text(), flush=True)
        if mode is not LiveMode.NONE:
            live, urls = LiveView.open(mode)
            sinks.append(live)
            if urls is not None:
                print(urls.instructions(), flush=True)
        if out is not None:
            from recorder.person_recording import RecordingSink

            sinks.insert(0, RecordingSink(out))  # finished first: a stuck viewer loses nothing
        if sys.stdout.isatty():
            sinks.append(StatusLine(sys.stdout))
        paced = device.name != DeviceKind.REPLAY.value
        pacer = WallClockPacer() if paced else None

        def on_episode(one: EpisodeReport) -> None:
            verdict = "kept" if one.kept else "discarded (the same seed again)"
            pacing = (
                f", {one.overruns} overruns, pacing error {100 * one.pacing_error:+.1f}%"
                if paced
                else ""
            )
            print(f"{describe(one.result)}: {verdict}{pacing}", flush=True)

        report = run_person(
            task,
            seed,
            device,
            config,
            sinks,
            render=out is not None or live is not None,
            pacer=pacer,
            max_episodes=args.episodes,
            on_episode=on_episode,
        )
    finally:
        device.close()
        if live is not None:
            live.close()
    kept = report.kept
    strict = sum(e.result.success_strict for e in kept)
    where = f" in {out}" if out is not None else ""
    print(
        f"{task}: {len(kept)} episodes kept{where} (strict {strict}/{len(kept)}), "
        f"{len(report.episodes) - len(kept)} discarded"
    )
    return 0


def extend_teleop(parser: argparse.ArgumentParser) -> None:
    """Add the person's flags to ``vtb teleop``; without ``--device`` it runs as before."""
    scripted: Callable[[argparse.Namespace], int] = parser.get_default("func")
    parser.add_argument(
        "--device",
        help=f"a person drives the leader with: {SPEC_HELP}. Episodes: keep, discard (the same "
        "seed again) or stop from the device, as lerobot-record does; --episodes then counts "
        "kept episodes",
    )
    parser.add_argument("--record", metavar="OUT", help="with --device: record into folder OUT")
    parser.add_argument(
        "--view",
        choices=["spawn", "serve", "none"],
        default="none",
        help="with --device: stream to a local viewer (spawn), serve gRPC and the web viewer "
        "on localhost ports for a remote machine (serve), or none (default)",
    )
    parser.add_argument(
        "--max-duration",
        type=float,
        default=120.0,
        help="with --device: seconds an episode may last (default 120)",
    )
    parser.add_argument(
        "--calibrate", action="store_true", help="with --device gamepad: print the mapping"
    )
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.description = (
        f"{parser.description or ''} With --device a person drives the leader instead "
        "(keys below); --record then writes each kept episode."
    )
    parser.epilog = f"--device keyboard {key_map_text()}\n\n--device {GAMEPAD_HELP}"

    def dispatch(args: argparse.Namespace) -> int:
        if args.device is None:
            refuse_given(args, PERSON_FLAGS, "without --device (a person at the leader)")
            return scripted(args)
        refuse_given(
            args,
            SCRIPTED_FLAGS,
            "with --device (a person's episodes render what the recording and the live view need)",
        )
        return _cmd_person(args)

    parser.set_defaults(func=dispatch)
