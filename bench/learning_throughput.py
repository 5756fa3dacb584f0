"""Steps per second of a simulated-teacher learning run, per task, on one core.

A step is everything of the loop but the end-of-episode updates: the oracle's
action, ``agent.predict`` for the teacher's view of the query, the teacher's
feedback, ``agent.step`` (with ICREATe's queries and passive rewarding) and the
environment step. End-of-episode updates are switched off here
(``episode_update_steps=0``); their cost is measured by ``bench/learner_latency.py``.

Run: ``python bench/learning_throughput.py [--episodes N]``.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import torch  # noqa: E402

from experiments.run import RunSpec, run_learning, task_teacher  # noqa: E402

TASKS = ("cartpole", "skiing", "pong", "enduro", "box_pushing", "goalkeeper", "pendulum_1d", "pendulum_2d")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--episodes",
        type=int,
        help="teaching episodes per task (default 4, CartPole 300: its untrained episodes last about 15 steps; "
        "the first episode is not timed)",
    )
    parser.add_argument("--tasks", default=",".join(TASKS), help="comma-separated task names")
    args = parser.parse_args()
    torch.set_num_threads(1)
    print(f"{'task':12} {'steps':>7} {'seconds':>8} {'steps/s':>8}")
    for task in args.tasks.split(","):
        spec = RunSpec(
            task,
            "ICREATe",
            0,
            task_teacher(task, feedback_episodes=args.episodes or (300 if task == "cartpole" else 4)),
            0,
            (("episode_update_steps", 0),),
            "bench",
        )
        ends: list[float] = []
        result = run_learning(spec, on_episode=lambda _, ends=ends: ends.append(time.perf_counter()))
        # time from the end of the first episode on, so that building the agent and env is not counted
        steps = sum(e["length"] for e in result.episodes[1:])
        seconds = ends[-1] - ends[0]
        print(f"{task:12} {steps:>7} {seconds:>8.1f} {steps / seconds:>8.0f}")


if __name__ == "__main__":
    main()
