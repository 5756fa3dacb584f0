"""The study's evaluation rule (``session.evaluation``): the task's cap and no-op starts, so that a session's
greedy episodes differ and end with the task, each with its outcome."""

import math

import numpy as np
import pytest

from learner import Agent, Prediction, QueryThresholds
from learner.queries import QueryDecision
from session import TeachingPlan
from session.evaluation import PolicyEvaluator, evaluate_policy
from tasks import get_task


def _agent(task, seed=0):
    return Agent(task.observation_shape, task.n_actions, "PL", seed=seed)


class ExpertAgent:
    """The task's expert in the agent's place: a deterministic greedy policy that finishes the course."""

    def __init__(self, task, env) -> None:
        self.oracle, self.env = task.make_oracle(), env
        self.thresholds = QueryThresholds(math.inf, math.inf)

    def wait(self) -> None:
        pass

    def predict(self, observation) -> Prediction:
        action = self.oracle.act(self.env, observation)
        return Prediction(action, np.ones(3) / 3, np.ones((1, 3)) / 3, 0.0, 0.0, QueryDecision(False, False))


def test_no_op_starts_make_a_deterministic_policy_play_different_episodes():
    task = get_task("skiing")
    env = task.make_env(seed=3, for_people=True, max_episode_steps=task.evaluation_cap)
    try:
        rng = np.random.default_rng(1)
        episodes = evaluate_policy(
            ExpertAgent(task, env), env, 3, task.evaluation_cap, noop_max=30, noop_action=task.noop_action, rng=rng
        )
    finally:
        env.close()
    assert all(e.finished and e.gates_remaining == 0 for e in episodes)
    noops = [e.noops for e in episodes]
    assert noops[0] == int(np.random.default_rng(1).integers(0, 31)) and all(0 <= n <= 30 for n in noops)
    assert len(set(noops)) > 1 and len({(e.length, e.episode_return) for e in episodes}) > 1
    for e in episodes:
        outcome = e.outcome()
        assert set(outcome) == {"return", "decisions", "finished", "gates_remaining", "noops"}
        assert outcome["decisions"] == e.length >= e.noops
        assert e.gates_remaining is not None  # Skiing reports its unpassed gates


def test_without_no_ops_the_evaluation_draws_nothing_and_keeps_its_episodes():
    task = get_task("cartpole")
    agent = _agent(task)
    env = task.make_env(seed=3)
    try:
        episodes = evaluate_policy(agent, env, 2, task.max_episode_steps)
    finally:
        env.close()
        agent.close()
    assert [e.noops for e in episodes] == [0, 0] and all(e.gates_remaining is None for e in episodes)
    with pytest.raises(ValueError, match="no-op starts .* need a noop_action and an rng"):
        evaluate_policy(agent, env, 1, 10, noop_max=3)


def test_the_plan_records_the_tasks_rule_and_the_evaluator_applies_it():
    task = get_task("skiing")
    assert (task.evaluation_cap, task.evaluation_noop_max) == (4500, 30)
    assert get_task("cartpole").evaluation_cap == get_task("cartpole").max_episode_steps
    plan = TeachingPlan(task, "PL", 7, 15.0, 1.0)
    record = plan.record()
    assert (record["evaluation_max_steps"], record["evaluation_noop_max"]) == (4500, 30)
    assert TeachingPlan(task, "PL", 7, 15.0, 1.0, evaluation_max_steps=50, evaluation_noop_max=0).record()[
        "evaluation_max_steps"
    ] == 50
    agent = _agent(task, 7)
    evaluator = PolicyEvaluator(agent, task, plan.evaluation_seed, 2, 40, noop_max=5)
    evaluator.start()
    episodes = evaluator.result()
    assert [e.length for e in episodes] == [40, 40]  # the cap of 40 decisions (a skier ends later)
    assert all(not e.finished for e in episodes)
    again = PolicyEvaluator(_agent(task, 7), task, plan.evaluation_seed, 2, 40, noop_max=5)
    again.start()
    assert [e.noops for e in again.result()] == [e.noops for e in episodes]  # no-ops from the evaluation seed


def test_a_task_longer_cap_is_the_environments_too():
    task = get_task("skiing")
    env = task.make_env(seed=0, max_episode_steps=1500)
    try:
        env.reset()
        steps, truncated, terminated = 0, False, False
        while not (terminated or truncated) and steps < 1200:
            _, _, terminated, truncated, _ = env.step(2)  # turn left until sideways: the skier stops
            steps += 1
    finally:
        env.close()
    assert steps == 1200 and not truncated  # the task's own cap of 1,000 no longer cuts it
