"""The final policy's performance: greedy episodes without feedback or learning (Sect. 4.1.2).

``evaluate_policy`` is the one evaluation routine: it plays ``episodes`` episodes
with the policy's own action at every decision (``agent.predict``: no learning, no
feedback) on the environment it is given, adding the truncation penalty of an
episode cut by the task's step cap (e.g. Skiing's unpassed gates). It counts the
decisions at which the condition would have asked, and the uncertain ones (u above
th, whatever the condition), as ``EpisodeCounts``. With ``noop_max`` each episode
starts with 0..noop_max no-op decisions (drawn uniformly from ``rng``; the ALE's no-op
starts, Machado et al. 2018), so that the episodes of a deterministic game and a greedy
policy differ; each ``EvaluationEpisode`` says whether it ended with the task
(``finished``), how many gates it left unpassed (``gates_remaining``, Skiing) and its no-ops.

The study's evaluation rule is the task's: ``Task.evaluation_cap`` (Skiing: 4,500
decisions, about 8 times the expert's course) and ``Task.evaluation_noop_max`` (Skiing:
30); ``TeachingPlan`` records both. The simulated-teacher tables keep their own rule
(the task's episode cap, no no-ops), fixed by their protocol.

Simulated runs evaluate on their own environment, after the teaching episodes;
the app evaluates on a separate environment in a worker thread
(``PolicyEvaluator``) so the frame loop keeps drawing meanwhile; an app that must
leave at once (a signal) cancels it, and it stops at its next decision. Its
``progress`` (episodes played of the planned, decisions, seconds since it started)
is for the screen that says what is happening while someone waits for it.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from concurrent.futures import wait as wait_for_futures
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from common.vocabulary import EpisodeCounts
from learner import Agent, UpdateCancelled
from session.errors import EvaluationCancelled
from tasks import Task, unfinished_episode_penalty


@dataclass(frozen=True)
class EvaluationEpisode:
    """One greedy episode of the final policy, without feedback."""

    episode_return: float
    counts: EpisodeCounts
    """Its length, the queries the condition would have made, and the uncertain ratios; no feedback."""
    finished: bool = False
    """It ended with the task (terminated), not at the cap."""
    gates_remaining: int | None = None
    """Gates it left unpassed at its end (``info["gates_remaining"]``: Skiing), None where the task has none."""
    noops: int = 0
    """No-op decisions it started with (part of its length and return)."""

    @property
    def length(self) -> int:
        """Number of decisions."""
        return self.counts.length

    def outcome(self) -> dict[str, object]:
        """What a store keeps of it beside its episode record: return, decisions, finished, gates, no-ops."""
        return {
            "return": round(self.episode_return, 3),
            "decisions": self.length,
            "finished": self.finished,
            "gates_remaining": self.gates_remaining,
            "noops": self.noops,
        }


def evaluate_policy(
    agent: Agent,
    env: gym.Env,
    episodes: int,
    max_steps: int,
    *,
    tick: Callable[[], None] | None = None,
    on_episode: Callable[[EvaluationEpisode], None] | None = None,
    noop_max: int = 0,
    noop_action: int | None = None,
    rng: np.random.Generator | None = None,
) -> tuple[EvaluationEpisode, ...]:
    """Play ``episodes`` greedy episodes of ``agent`` on ``env``; ``tick`` is called after every decision.

    ``noop_max`` > 0 starts each episode with ``rng.integers(0, noop_max + 1)`` decisions of ``noop_action``.
    """
    if noop_max and (noop_action is None or rng is None):
        raise ValueError(f"no-op starts (noop_max {noop_max}) need a noop_action and an rng, got {noop_action}, {rng}")
    agent.wait()
    results = []
    for _ in range(episodes):
        observation, _ = env.reset()
        total, length, terminated, truncated, info = 0.0, 0, False, False, {}
        tallies = dict.fromkeys(("qe", "qa", "q", "ue", "ua", "u"), 0)
        noops = int(rng.integers(0, noop_max + 1)) if noop_max else 0
        while length < noops and not (terminated or truncated):
            observation, reward, terminated, truncated, info = env.step(noop_action)
            total += float(reward)
            length += 1
            if tick is not None:
                tick()
        while length < max_steps and not (terminated or truncated):
            prediction = agent.predict(observation)
            ue = prediction.epistemic_uncertainty > agent.thresholds.epistemic
            ua = prediction.aleatoric_uncertainty > agent.thresholds.aleatoric
            tallies["qe"] += prediction.query.epistemic
            tallies["qa"] += prediction.query.aleatoric
            tallies["q"] += prediction.query.query
            tallies["ue"] += ue
            tallies["ua"] += ua
            tallies["u"] += ue or ua
            observation, reward, terminated, truncated, info = env.step(prediction.policy_action)
            total += float(reward)
            length += 1
            if tick is not None:
                tick()
        total += unfinished_episode_penalty(terminated, info)  # e.g. Skiing's unpassed gates
        counts = EpisodeCounts.from_tallies(
            length,
            queries_epistemic=tallies["qe"],
            queries_aleatoric=tallies["qa"],
            queries_total=tallies["q"],
            uncertain_epistemic=tallies["ue"],
            uncertain_aleatoric=tallies["ua"],
            uncertain_any=tallies["u"],
        )
        gates = info.get("gates_remaining")
        episode = EvaluationEpisode(total, counts, bool(terminated), None if gates is None else int(gates), noops)
        results.append(episode)
        if on_episode is not None:
            on_episode(episode)
    return tuple(results)


@dataclass(frozen=True)
class EvaluationProgress:
    """How far a background evaluation is."""

    episodes_done: int
    episodes: int
    """Episodes planned."""
    decisions: int
    """Decisions played so far, over all episodes."""
    seconds: float
    """Real seconds since it started (0 before)."""
    episode_decisions: int = 0
    """Decisions of the episode being played."""
    max_steps: int = 0
    """Cap of an episode in decisions (0: unknown)."""

    @property
    def share(self) -> float:
        """0..1: episodes played plus the share of its cap the current one has played, over the planned."""
        if self.episodes <= 0:
            return 1.0
        current = min(1.0, self.episode_decisions / self.max_steps) if self.max_steps > 0 else 0.0
        return min(1.0, (min(self.episodes_done, self.episodes) + current) / self.episodes)

    @property
    def text(self) -> str:
        """'episode 2 of 3' (the one being played) or 'all 3 episodes played'."""
        if self.episodes_done >= self.episodes:
            return f"all {self.episodes} episodes played"
        return f"episode {self.episodes_done + 1} of {self.episodes}"


def _evaluate_on_new_environment(
    agent: Agent,
    task: Task,
    seed: int,
    episodes: int,
    max_steps: int,
    tick: Callable[[], None],
    on_episode: Callable[[EvaluationEpisode], None] | None = None,
    noop_max: int = 0,
) -> tuple[EvaluationEpisode, ...]:
    env = task.make_env(seed=seed, render_mode=None, for_people=True, max_episode_steps=max_steps)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(NOOP_KEY,))) if noop_max else None
    try:
        return evaluate_policy(
            agent, env, episodes, max_steps, tick=tick, on_episode=on_episode,
            noop_max=noop_max, noop_action=task.noop_action, rng=rng,
        )
    finally:
        env.close()
        agent.close()


NOOP_KEY = 0x4E4F4F50
"""Spawn key of the no-op counts' generator, a child of the evaluation seed (the environment has the seed itself)."""


class PolicyEvaluator:
    """``evaluate_policy`` on a new environment of ``task`` (seeded ``seed``, capped at ``max_steps``) in a worker
    thread, each episode starting with 0..``noop_max`` no-ops drawn from a child of ``seed``.

    The evaluator owns the agent from ``start`` on and closes it at the end; the
    frame loop polls ``done`` and keeps drawing meanwhile.
    """

    def __init__(
        self,
        agent: Agent,
        task: Task,
        seed: int,
        episodes: int,
        max_steps: int,
        *,
        noop_max: int = 0,
        perf_counter: Callable[[], float] = time.perf_counter,
    ) -> None:
        self._args = (agent, task, seed, episodes, max_steps)
        self.noop_max = noop_max
        self.episodes = episodes
        self.max_steps = max_steps
        self._executor: ThreadPoolExecutor | None = None
        self._future: Future | None = None
        self._cancelled = threading.Event()
        self._perf = perf_counter
        self._started_at: float | None = None
        self._decisions = 0
        self._decisions_before = 0  # at the end of the last episode played
        self._episodes_done = 0  # written by the worker only; an int read from the frame loop is safe

    def start(self) -> None:
        """Begin in the background."""
        self._started_at = self._perf()
        self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="icreate-evaluation")
        self._future = self._executor.submit(
            _evaluate_on_new_environment, *self._args, self._tick, self._episode, self.noop_max
        )

    def _tick(self) -> None:
        if self._cancelled.is_set():
            raise EvaluationCancelled("the evaluation was cancelled")
        self._decisions += 1

    def _episode(self, episode: EvaluationEpisode) -> None:
        self._decisions_before = self._decisions
        self._episodes_done += 1

    @property
    def progress(self) -> EvaluationProgress:
        """Episodes played of the planned, decisions and seconds so far."""
        seconds = 0.0 if self._started_at is None else max(0.0, self._perf() - self._started_at)
        decisions, done = self._decisions, self._episodes_done
        current = 0 if done >= self.episodes else decisions - self._decisions_before
        return EvaluationProgress(done, self.episodes, decisions, seconds, current, self.max_steps)

    def wait(self, timeout: float | None = None) -> bool:
        """Wait at most ``timeout`` seconds for the episodes; True when they are played (or the evaluation failed)."""
        if self._future is None:
            raise RuntimeError("the evaluation was not started")
        wait_for_futures((self._future,), timeout)
        return self._future.done()

    def cancel(self) -> None:
        """Stop at the next decision (the agent's last update too), wait for the worker to end, discard the episodes.

        For leaving at once (a signal): it takes a gradient step or a decision,
        not the episodes. An error of the evaluation other than the cancellation is raised.
        """
        if self._future is None:
            raise RuntimeError("the evaluation was not started")
        self._cancelled.set()
        self._args[0].cancel_update()  # the worker may still wait for the last update before its first episode
        try:
            error = self._future.exception()
        finally:
            if self._executor is not None:
                self._executor.shutdown(wait=True)
                self._executor = None
        if error is not None and not isinstance(error, EvaluationCancelled | UpdateCancelled):
            raise error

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
