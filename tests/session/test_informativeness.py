"""Whether the agent's queries carry information: AUROC, lift, the report and its audit (known answers)."""

import json
import math

import numpy as np
import pytest

from experiments.run import RunSpec, run_learning, task_teacher
from learner import Correction, Evaluation, QueryThresholds, StepResult
from session import InformativenessAudit, InformativenessReport
from session.informativeness import BINS, FIRST_THIRD, MEASURES, auroc, informativeness_report, query_lift


def test_auroc_known_answers():
    assert auroc([0.1, 0.2, 0.8, 0.9], [False, False, True, True]) == 1.0
    assert auroc([0.1, 0.2, 0.8, 0.9], [True, True, False, False]) == 0.0
    assert auroc([0.5, 0.5, 0.5], [True, False, True]) == 0.5
    # pairs (positive, negative): (0.4, 0.1) 1, (0.4, 0.4) 1/2, (0.8, 0.1) 1, (0.8, 0.4) 1: 3.5 of 4
    assert auroc([0.1, 0.4, 0.4, 0.8], [False, True, False, True]) == 0.875
    # positives 1, 2, 3 against negatives 2, 2: 0 + 0 + 1/2 + 1/2 + 1 + 1 = 3 of 6
    assert auroc([1, 2, 2, 2, 3], [True, False, True, False, True]) == 0.5
    assert math.isnan(auroc([0.1, 0.2], [True, True])) and math.isnan(auroc([], []))
    with pytest.raises(ValueError, match="one equal length"):
        auroc([0.1, 0.2], [True])
    with pytest.raises(ValueError, match="without NaN"):
        auroc([0.1, math.nan], [True, False])


def test_auroc_is_the_mann_whitney_statistic():
    rng = np.random.default_rng(0)
    scores = rng.integers(0, 5, 40).astype(float)  # many ties
    positives = rng.random(40) < 0.4
    pos, neg = scores[positives], scores[~positives]
    pairs = (pos[:, None] > neg[None, :]).sum() + 0.5 * (pos[:, None] == neg[None, :]).sum()
    assert auroc(scores, positives) == pytest.approx(pairs / (len(pos) * len(neg)))


def test_query_lift_known_answers():
    wrong = [True, True, False, False, True, False]
    # wrong at 2 of the 3 queried steps, 1 of the 3 others
    assert query_lift(wrong, [True, True, True, False, False, False]) == pytest.approx(2.0)
    assert query_lift(wrong, [False, False, True, True, False, False]) == 0.0
    assert math.isnan(query_lift(wrong, [False] * 6))  # nothing queried
    assert math.isnan(query_lift(wrong, [True] * 6))  # nothing unqueried
    assert math.isnan(query_lift([True, False], [True, False]))  # never wrong unqueried: the denominator is 0
    with pytest.raises(ValueError, match="one equal length"):
        query_lift([True], [True, False])


class _Inner:
    """A recorder that keeps every call as it came."""

    def __init__(self):
        self.calls = []

    def step(self, **kwargs):
        self.calls.append(("step", kwargs))
        return len(self.calls)

    def end_episode(self, thresholds, **kwargs):
        self.calls.append(("end", thresholds, kwargs))

    def evaluation_episode(self, episode, *, now=None):
        self.calls.append(("evaluation", episode))

    def event(self, kind, payload=None, *, now=None):
        self.calls.append(("event", kind))

    def finish(self, status="completed"):
        self.calls.append(("finish", status))


def _result(policy, epistemic, aleatoric, *, eq=False, aq=False):
    return StepResult(
        episode=0,
        t=0,
        policy_action=policy,
        action=policy,
        probabilities=np.full(3, 1 / 3),
        epistemic_uncertainty=epistemic,
        aleatoric_uncertainty=aleatoric,
        query_epistemic=eq,
        query_aleatoric=aq,
        corrected=False,
        evaluation=0,
        evaluation_credited=False,
        passive_reward=False,
        updated=False,
        on_hold=False,
        unsure=False,
    )


# (oracle, in region, feedback, result): two episodes; th_e 0.5 in the first, 0.95 in the second
EPISODE_1 = [
    (0, False, (Correction(0),), _result(0, 0.2, 0.1)),  # a right correction of s_0 (u_a 0.1)
    (1, False, (Evaluation(-1),), _result(0, 0.9, 0.7, eq=True)),  # a wrong evaluation of (s_0, a_0): u_a 0.1
    (1, True, (Correction(0),), _result(1, 0.6, 0.8, aq=True)),  # a wrong correction of s_2 (u_a 0.8)
    (1, None, (), None),  # a person playing: not the agent's decision
]
EPISODE_2 = [(2, None, (), _result(1, 0.9, 0.3))]


def _audited(on_step=None, inner=None):
    inner = inner or _Inner()
    seen = iter([])
    audit = InformativenessAudit(inner, lambda: next(seen)[0], lambda: current[1], on_step=on_step)
    obs = np.zeros(2)
    for episode, threshold in ((EPISODE_1, 0.5), (EPISODE_2, 0.95)):
        for step in episode:
            current = step
            seen = iter([step])
            audit.step(now=0.0, observation=obs, executed_action=0, env_reward=1.0, feedback=step[2], result=step[3])
        audit.end_episode(QueryThresholds(threshold, 0.5), episode_return=1.0)
    return audit, inner


def test_the_audit_reports_a_known_run():
    audit, _ = _audited()
    report = audit.report()
    assert report.decisions == 4 and report.agent_wrong_share == 0.5  # wrong at decisions 1 and 4
    assert report.auroc_epistemic_agent_wrong == 1.0  # u_e 0.9, 0.9 against 0.2, 0.6
    assert report.auroc_aleatoric_agent_wrong == 0.5  # u_a 0.7, 0.3 against 0.1, 0.8
    # labels (u_a at the labelled state, wrong): (0.1, no), (0.1, yes) for the evaluation of s_0, (0.8, yes)
    assert report.labels == 3 and report.auroc_aleatoric_label_wrong == 0.75
    assert report.auroc_aleatoric_region == 1.0  # u_a 0.8 in the region against 0.1, 0.7 outside
    assert report.lift_epistemic == pytest.approx(3.0)  # 1 of 1 queried wrong, 1 of 3 unqueried
    assert report.lift_aleatoric == 0.0
    assert sum(report.bin_epistemic_uncertain) == 2  # 0.9 and 0.6 > 0.5; 0.9 is not > 0.95 in episode 2
    assert [i for i, n in enumerate(report.bin_decisions) if n] == [0, 15, 30, 45]  # decision i in bin i * 60 // 4
    assert report.first_third("epistemic") == 0.5 and report.last_third("epistemic") == 0.0
    assert report.first_tenth("epistemic") == 0.0 and report.last_quarter("epistemic") == 0.0
    assert report.per_tenth("aleatoric")[5] == 1.0 and math.isnan(report.per_tenth("aleatoric")[1])
    assert (report.decisions_in_region, report.decisions_outside_region) == (1, 2)
    assert (report.aleatoric_queries_in_region, report.aleatoric_queries_outside_region) == (1, 0)
    assert (report.epistemic_queries_in_region, report.epistemic_queries_outside_region) == (0, 1)
    assert report.aleatoric_query_share_region == 1.0 and report.aleatoric_query_share_outside == 0.0
    assert math.isnan(report.aleatoric_region_ratio)  # no aleatoric query outside
    assert report.query_share == 0.5 and report.region_share == pytest.approx(1 / 3)
    quantiles = report.uncertainty_quantiles  # of u_e 0.2, 0.9, 0.6, 0.9 and u_a 0.1, 0.7, 0.8, 0.3
    assert len(quantiles["levels"]) == 101 and quantiles["levels"][50] == 0.5
    assert (quantiles["epistemic"][0], quantiles["epistemic"][50], quantiles["epistemic"][100]) == pytest.approx(
        (0.2, 0.75, 0.9)
    )
    assert quantiles["aleatoric"][50] == pytest.approx(0.5)
    with pytest.raises(ValueError, match="expected a query kind"):
        report.first_tenth("both")
    # the label audit it extends judged the same labels, the person's step included in its steps
    assert audit.tally.as_dict() == {
        "teaching_steps": 5,
        "teacher_labels": 3,
        "teacher_labels_right": 1,
        "passive_labels": 0,
        "passive_labels_right": 0,
        "correction_labels": 2,
        "correction_labels_right": 1,
    }


def test_every_call_is_handed_on_unchanged_and_each_steps_audit_follows_its_record():
    sunk, inner = [], _Inner()
    _audited(on_step=lambda *audit_of_step: sunk.append((len(inner.calls), audit_of_step)), inner=inner)
    steps = [c for c in inner.calls if c[0] == "step"]
    assert [s[1]["result"] for s in steps] == [s[3] for s in EPISODE_1 + EPISODE_2]
    assert [s[1]["feedback"] for s in steps] == [s[2] for s in EPISODE_1 + EPISODE_2]
    assert [c[0] for c in inner.calls] == ["step"] * 4 + ["end"] + ["step", "end"]
    # (oracle action, the step's label right, in the region), each after its step was recorded
    assert sunk == [
        (1, (0, True, False)),
        (2, (1, False, False)),
        (3, (1, False, True)),
        (4, (1, None, None)),
        (6, (2, None, None)),
    ]


def test_a_report_round_trips_through_json_and_checks_its_bins():
    report = _audited()[0].report()
    text = json.dumps(report.as_dict(), allow_nan=False)  # NaN is stored as null
    again = InformativenessReport.from_dict(json.loads(text))
    assert again.as_dict() == report.as_dict() and math.isnan(again.aleatoric_region_ratio)
    assert set(again.measures()) == set(MEASURES)
    empty = InformativenessAudit(_Inner(), lambda: 0).report()  # no decision: NaN measures, stored as null
    assert empty.decisions == 0 and math.isnan(empty.agent_wrong_share)
    stored = json.loads(json.dumps(empty.as_dict(), allow_nan=False))
    assert stored["uncertainty_quantiles"]["epistemic"][0] is None
    assert InformativenessReport.from_dict(stored).as_dict() == stored
    broken = report.as_dict() | {"bin_decisions": [1] * 59}
    with pytest.raises(ValueError, match="expected 60 counts, got 59"):
        InformativenessReport.from_dict(broken)
    with pytest.raises(ValueError, match="expected the key 'decisions'"):
        InformativenessReport.from_dict({})


def test_shares_of_spans_of_a_long_run():
    n = 600  # ten decisions per bin; epistemic queries at every decision of the first 100, none after
    epistemic = np.linspace(1.0, 0.0, n)
    queried = np.arange(n) < 100
    report = informativeness_report(
        epistemic=epistemic,
        aleatoric=np.zeros(n),
        query_epistemic=queried,
        query_aleatoric=np.zeros(n, bool),
        agent_wrong=queried,
        epistemic_threshold=np.full(n, 0.5),
        in_region=np.full(n, -1, np.int8),
        label_aleatoric=np.zeros(0),
        label_wrong=np.zeros(0, bool),
    )
    assert report.bin_decisions == (10,) * BINS and sum(report.bin_epistemic_uncertain) == 300
    assert report.first_tenth("epistemic") == 1.0 and report.last_quarter("epistemic") == 0.0
    assert report.query_share_over("epistemic", FIRST_THIRD) == 0.5
    assert report.per_tenth("epistemic") == (1.0, 40 / 60) + (0.0,) * 8
    assert report.auroc_epistemic_agent_wrong == 1.0 and math.isnan(report.lift_epistemic)  # never wrong unqueried
    assert math.isnan(report.auroc_aleatoric_region) and report.decisions_in_region == 0  # no region information
    assert math.isnan(report.aleatoric_query_share_region)


def test_a_simulated_run_reports_over_its_teaching_decisions():
    spec = RunSpec(
        "cartpole", "ICREATe", 0, task_teacher("cartpole", feedback_episodes=4), 2, (("episode_update_steps", 10),)
    )
    result = run_learning(spec)
    report = InformativenessReport.from_dict(result.informativeness)
    teaching = [e for e in result.episodes if e["teaching"]]
    assert report.decisions == result.audit["teaching_steps"] == sum(e["length"] for e in teaching)
    assert sum(report.bin_epistemic_queries) == sum(e["queries_epistemic"] for e in teaching)
    assert sum(report.bin_aleatoric_queries) == sum(e["queries_aleatoric"] for e in teaching)
    assert report.labels == result.audit["teacher_labels"]
    assert 0.0 <= report.auroc_epistemic_agent_wrong <= 1.0
