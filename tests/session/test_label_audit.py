"""The label audit: which labels that reached the agent agree with the oracle where they land."""

import numpy as np

from experiments.run import RunSpec, run_learning, task_teacher
from learner import HOLD_ON, Correction, Evaluation
from session import LabelAudit
from session.audit import label_is_right


class _Inner:
    def __init__(self):
        self.calls = []

    def step(self, **kwargs):
        self.calls.append(("step", kwargs["executed_action"]))

    def end_episode(self, thresholds, **kwargs):
        self.calls.append(("end", kwargs["episode_return"]))

    def evaluation_episode(self, episode, *, now=None):
        self.calls.append(("evaluation", episode))

    def event(self, kind, payload=None, *, now=None):
        self.calls.append(("event", kind))

    def finish(self, status="completed"):
        self.calls.append(("finish", status))


class _Passive:
    passive_reward = True


def test_label_rules_against_the_oracle():
    assert label_is_right(Correction(2), 2, None) is True
    assert label_is_right(Correction(1), 2, (0, 0)) is False
    # an evaluation judges a_{t-1} against the oracle in s_{t-1} (Eq. 9)
    assert label_is_right(Evaluation(1), 0, (1, 1)) is True
    assert label_is_right(Evaluation(-1), 0, (1, 1)) is False
    assert label_is_right(Evaluation(-1), 0, (1, 2)) is True
    assert label_is_right(Evaluation(1), 0, None) is None
    assert label_is_right(HOLD_ON, 0, (1, 1)) is None


def test_the_audit_tallies_a_known_episode_and_hands_every_call_on():
    oracle = iter([0, 1, 1, 0])
    inner = _Inner()
    audit = LabelAudit(inner, lambda: next(oracle))
    obs = np.zeros(2, dtype=np.float32)
    audit.step(now=0.0, observation=obs, executed_action=0, env_reward=1.0, feedback=(Correction(0),))  # right
    audit.step(now=0.1, observation=obs, executed_action=0, env_reward=1.0, feedback=(Evaluation(1),))  # right
    audit.step(now=0.2, observation=obs, executed_action=1, env_reward=1.0, feedback=(Evaluation(1),))  # wrong
    audit.step(now=0.3, observation=obs, executed_action=1, env_reward=1.0, result=_Passive())  # wrong
    audit.end_episode(None, episode_return=4.0)
    audit.finish()
    assert audit.tally.as_dict() == {
        "teaching_steps": 4,
        "teacher_labels": 3,
        "teacher_labels_right": 2,
        "passive_labels": 1,
        "passive_labels_right": 0,
        "correction_labels": 1,
        "correction_labels_right": 1,
    }
    assert inner.calls == [("step", 0), ("step", 0), ("step", 1), ("step", 1), ("end", 4.0), ("finish", "completed")]


def test_a_run_reports_its_label_audit():
    spec = RunSpec(
        "cartpole", "ICREATe", 0, task_teacher("cartpole", feedback_episodes=4), 1, (("episode_update_steps", 10),)
    )
    result = run_learning(spec)
    audit = result.audit
    teaching = [e for e in result.episodes if e["teaching"]]
    assert audit["teaching_steps"] == sum(e["length"] for e in teaching)
    assert audit["teacher_labels"] == sum(e["corrections"] + e["rewards"] + e["punishments"] for e in teaching)
    assert audit["teacher_labels"] == audit["teacher_delivered"] == audit["teacher_decided"]
    assert audit["passive_labels"] == sum(e["passive_rewards"] for e in teaching)
    # 40% mistakes: about 60% of the teacher's labels are right
    assert 0.45 < audit["teacher_labels_right"] / audit["teacher_labels"] < 0.75
    assert audit["teacher_mistakes"] == audit["teacher_labels"] - audit["teacher_labels_right"]
