"""Does the hidden variation matter? Replay one demonstration's commanded joints, open loop,
on episodes that share its visible placement but draw their own hidden contact parameters.

Run: ``uv run python scripts/replay_check.py --task pump_bottle --episodes 10``. Prints the
strict success of the replay beside that of the force-regulating scripted operator.
"""

from __future__ import annotations

import argparse

import teleop  # noqa: F401  (headless GL before mujoco loads)
from teleop.command_source import JointCommand
from teleop.session import Episode
from teleop.taskdev.check_runs import Replay, SameVisible
from teleop.tasks.registry import TASKS


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="pump_bottle", help=", ".join(TASKS.names()))
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=100, help="seed of the replayed demo")
    args = parser.parse_args()
    demo = Episode(args.task, args.seed, render=False)
    commands: list[JointCommand] = []
    original = demo.source.step

    def recording_step(follower, cue):
        command = original(follower, cue)
        commands.append(command)
        return command

    demo.source.step = recording_step  # type: ignore[method-assign]
    demo_result = demo.run()
    print(f"demo seed {args.seed}: strict={demo_result.success_strict}")
    task = SameVisible(TASKS.create(args.task), demo.variation.visible)
    replayed = tuple(commands)
    replay_ok = operator_ok = 0
    for i in range(1, args.episodes + 1):
        seed = args.seed + i
        with Episode(task, seed, render=False, source_factory=lambda *_: Replay(replayed)) as ep:
            replay = ep.run()
        with Episode(task, seed, render=False) as ep:
            scripted = ep.run()
        replay_ok += replay.success_strict
        operator_ok += scripted.success_strict
        hidden = {k: round(v, 4) for k, v in replay.variation.hidden.items()}
        print(
            f"seed {seed}: replay strict={replay.success_strict} "
            f"operator strict={scripted.success_strict} hidden={hidden}"
        )
    n = args.episodes
    print(f"{args.task}: replay strict {replay_ok}/{n}, scripted operator strict {operator_ok}/{n}")


if __name__ == "__main__":
    main()
