"""The final policy's performance: greedy episodes without feedback, off screen, in a worker thread.

After a teaching session (Sect. 4.1.2, "the final average performance of the
obtained policies"), ``PolicyEvaluator`` waits for the agent's last episode
update, then plays ``episodes`` episodes on a separate environment with the
policy's own action at every decision (``agent.predict``, no learning, no
feedback). The frame loop polls ``done`` and keeps drawing meanwhile. The
evaluator owns the agent from ``start`` on and closes it at the end.
"""

from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor

from app.live.recording import EvaluationEpisode
from learner import Agent
from tasks import Task, unfinished_episode_penalty


def evaluate_policy(
    agent: Agent, task: Task, seed: int, episodes: int, max_steps: int
) -> tuple[EvaluationEpisode, ...]:
    """Play ``episodes`` greedy episodes of ``agent`` on a new environment seeded with ``seed``."""
    agent.wait()
    results = []
    env = task.make_env(seed=seed, render_mode=None, for_people=True)
    try:
        for _ in range(episodes):
            observation, _ = env.reset()
            total, length, terminated, info = 0.0, 0, False, {}
            counts = dict.fromkeys(("qe", "qa", "q", "ue", "ua", "u"), 0)
            while length < max_steps:
                prediction = agent.predict(observation)
                ue = prediction.epistemic_uncertainty > agent.thresholds.epistemic
                ua = prediction.aleatoric_uncertainty > agent.thresholds.aleatoric
                counts["qe"] += prediction.query.epistemic
                counts["qa"] += prediction.query.aleatoric
                counts["q"] += prediction.query.query
                counts["ue"] += ue
                counts["ua"] += ua
                counts["u"] += ue or ua
                observation, reward, terminated, truncated, info = env.step(prediction.policy_action)
                total += float(reward)
                length += 1
                if terminated or truncated:
                    break
            total += unfinished_episode_penalty(terminated, info)  # e.g. Skiing's unpassed gates
            results.append(
                EvaluationEpisode(
                    total, length, counts["qe"], counts["qa"], counts["q"], counts["ue"], counts["ua"], counts["u"]
                )
            )
    finally:
        env.close()
        agent.close()
    return tuple(results)


class PolicyEvaluator:
    """Runs ``evaluate_policy`` in a worker thread."""

    def __init__(self, agent: Agent, task: Task, seed: int, episodes: int, max_steps: int) -> None:
        self._args = (agent, task, seed, episodes, max_steps)
        self._executor: ThreadPoolExecutor | None = None
        self._future: Future | None = None

    def start(self) -> None:
        """Begin in the background."""
        self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="icreate-evaluation")
        self._future = self._executor.submit(evaluate_policy, *self._args)

    @property
    def done(self) -> bool:
        """The episodes are played (or the evaluation failed; ``result`` raises then)."""
        return self._future is not None and self._future.done()

    def result(self) -> tuple[EvaluationEpisode, ...]:
        """The episodes, waiting for them if needed; re-raises an error of the worker."""
        if self._future is None:
            raise RuntimeError("the evaluation was not started")
        try:
            return self._future.result()
        finally:
            if self._executor is not None:
                self._executor.shutdown(wait=True)
                self._executor = None
