"""A known study for the analysis tests, built through the StudyLedger API from formulas the tests recompute.

Five conditions (the paper's), participants P01-P06 finish all of them; P03's
second session is interrupted once and redone; P04 answers the SUS of its third
condition twice; P07 finishes two conditions and stops in the third session
(interrupted); P08 withdraws before any session; a simulated participant has one
run. Answers, steps and episodes of participant i (its index) in condition j
(its index in the configuration) follow the functions below (answers are seeded draws), which the tests use
to recompute every number by hand.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from types import SimpleNamespace

import numpy as np
import pytest

from data import EpisodeRecord, SessionRecord, StepRecord, StudyLedger, StudyStore
from study_protocol import NO_FORMS, PAPER_CONDITIONS, PhaseKind, default_config

CONDITIONS = PAPER_CONDITIONS
SUS_ITEMS = [f"q{n}" for n in range(1, 11)]
TLX_ITEMS = ["mental_demand", "physical_demand", "temporal_demand", "performance", "effort", "frustration"]
ACCEPTANCE_ITEMS = [f"q{n}" for n in range(1, 10)]
STEP_SECONDS = 0.5
EPISODE_STEPS = 8
COMPLETE = ("P01", "P02", "P03", "P04", "P05", "P06")
STOPPED = "P07"
WITHDRAWN = "P08"


def _draws(i: int, j: int, form: int, low: int, high: int, n: int) -> list[int]:
    return [int(v) for v in np.random.default_rng([i, j, form]).integers(low, high, n)]


def sus_answers(i: int, j: int) -> dict[str, int]:
    return dict(zip(SUS_ITEMS, _draws(i, j, 1, 1, 6, 10), strict=True))


def tlx_answers(i: int, j: int) -> dict[str, int]:
    return {item: 5 * v for item, v in zip(TLX_ITEMS, _draws(i, j, 2, 0, 21, 6), strict=True)}


def acceptance_answers(i: int, j: int) -> dict[str, int]:
    return dict(zip(ACCEPTANCE_ITEMS, _draws(i, j, 3, 1, 6, 9), strict=True))


FORMS = {"sus": sus_answers, "tlx": tlx_answers, "acceptance": acceptance_answers}


def n_steps(i: int, j: int) -> int:
    return 20 + 4 * j + 3 * i


def step_fields(i: int, j: int, k: int) -> dict:
    """Feedback, passive reward and query of step k."""
    fields: dict = {}
    if k % 5 == (i + j) % 5:
        fields.update(feedback_kind="correction", feedback_label=k % 3)
    elif k % 7 == 1:
        fields.update(feedback_kind="reward", feedback_label=1)
    elif k % 11 == j:
        fields.update(feedback_kind="punishment", feedback_label=-1)
    elif k % 6 == 3 and j == 4:
        fields.update(passive=True)
    elif k % 9 == 4:
        fields.update(feedback_kind="hold", feedback_label=1)
    if j > 0 and k % 4 == i % 4:
        fields.update(query=True, query_cause=("epistemic", "aleatoric", "both")[k % 3])
    return fields


def episode_return(i: int, j: int, e: int) -> float:
    return -100.0 + 10.0 * e + 3.0 * j + 1.5 * i * (j % 3)


def episode_ratios(i: int, j: int, e: int) -> tuple[float, float, float]:
    epistemic = 1.0 / (e + 2 + j)
    aleatoric = ((i + e + j) % 4) / 8.0
    return epistemic, aleatoric, min(1.0, epistemic + aleatoric)


def evaluation_returns(i: int, j: int) -> list[float]:
    return [-50.0 + i + j, -40.0 + 2 * i] if j % 2 == 0 else []


def cut_episode(i: int, j: int) -> bool:
    """The last (partial) episode of the session has no record (the app writes none for a cut-off episode)."""
    return (i + j) % 3 == 0


def start_time(i: int, j: int) -> float:
    return 1000.0 * (i + 1) + 100.0 * j


@dataclass
class Built:
    path: object
    participant_index: dict
    redone_session: int
    stopped_session: int
    superseded_sus: dict


def _write_session(store: StudyStore, sid: int, i: int, j: int) -> None:
    count = n_steps(i, j)
    t0 = start_time(i, j)
    steps = [
        StepRecord(
            session_id=sid,
            step_index=k,
            episode_index=k // EPISODE_STEPS,
            episode_step=k % EPISODE_STEPS,
            monotonic_time=t0 + k * STEP_SECONDS,
            wall_time=1e9 + t0 + k * STEP_SECONDS,
            policy_action=0,
            executed_action=0,
            epistemic_uncertainty=0.1,
            aleatoric_uncertainty=0.2,
            **step_fields(i, j, k),
        )
        for k in range(count)
    ]
    store.append_steps(steps)
    episodes = (count + EPISODE_STEPS - 1) // EPISODE_STEPS
    last_full = count % EPISODE_STEPS == 0
    for e in range(episodes):
        if e == episodes - 1 and not last_full and cut_episode(i, j):
            continue
        ue, ua, uany = episode_ratios(i, j, e)
        length = min(EPISODE_STEPS, count - e * EPISODE_STEPS)
        store.append_episode(
            EpisodeRecord(
                sid,
                e,
                episode_return(i, j, e),
                length,
                uncertain_ratio_epistemic=ue,
                uncertain_ratio_aleatoric=ua,
                uncertain_ratio_any=uany,
            )
        )
    for n, value in enumerate(evaluation_returns(i, j)):
        store.append_episode(EpisodeRecord(sid, episodes + n, value, 50, evaluation=True))


def _answers(instrument: str, i: int, j: int) -> dict[str, int]:
    return FORMS[instrument](i, j)


def build_study(path, people=(*COMPLETE, STOPPED, WITHDRAWN), *, simulated=True) -> Built:
    """Create the known study at ``path`` (see the module docstring), with ``people`` only if given."""
    redone_session = stopped_session = -1
    superseded: dict = {}
    index: dict = {}
    ticks = itertools.count()
    with StudyStore.create(
        path, replace(default_config(), forms=NO_FORMS), clock=lambda: 1e9 + next(ticks), sync_interval_s=None
    ) as store:
        ledger = StudyLedger(store)
        for pid in people:
            record = ledger.add_participant(pid)
            i = record.participant_index
            index[pid] = i
            while (phase := ledger.progress(pid).current) is not None:
                if pid == WITHDRAWN and phase.kind is PhaseKind.PRACTICE:
                    ledger.withdraw(pid, reason="declined to continue")
                    break
                if pid == STOPPED and phase.kind is PhaseKind.SESSION and phase.position == 3:
                    ledger.begin_phase(pid, phase.id)
                    stopped_session = ledger.start_phase_session(pid, phase.id)
                    _write_session(store, stopped_session, i, CONDITIONS.index(phase.condition))
                    store.end_session(stopped_session, status="interrupted")
                    break
                ledger.begin_phase(pid, phase.id)
                j = CONDITIONS.index(phase.condition) if phase.condition else None
                if phase.kind is PhaseKind.SESSION:
                    if pid == "P03" and phase.position == 2:
                        redone_session = ledger.start_phase_session(pid, phase.id)
                        store.append_steps(
                            [
                                StepRecord(
                                    redone_session,
                                    k,
                                    0,
                                    k,
                                    float(k),
                                    1e9 + k,
                                    0,
                                    0,
                                    feedback_kind="correction",
                                    feedback_label=1,
                                )
                                for k in range(5)
                            ]
                        )
                        ledger.begin_phase(pid, phase.id)  # the app died: the phase is begun again
                    sid = ledger.start_phase_session(pid, phase.id)
                    _write_session(store, sid, i, j)
                    store.end_session(sid)
                elif phase.kind is PhaseKind.PRACTICE:
                    store.end_session(ledger.start_phase_session(pid, phase.id))
                elif phase.kind is PhaseKind.QUESTIONNAIRE:
                    if pid == "P04" and phase.position == 3 and phase.instrument == "sus":
                        first = ledger.record_questionnaire(pid, "sus", dict.fromkeys(SUS_ITEMS, 3), phase_id=phase.id)
                        superseded = {"form_id": first[0].form_id, "condition": phase.condition}
                        ledger.begin_phase(pid, phase.id)
                    ledger.record_questionnaire(
                        pid, phase.instrument, _answers(phase.instrument, i, j), phase_id=phase.id
                    )
                ledger.complete_phase(pid, phase.id)
        if not simulated:
            return Built(path, index, redone_session, stopped_session, superseded)
        ledger.add_simulated_participant("sim")
        sim = store.start_session(SessionRecord("sim", "simulated", "cartpole", 1e9, condition="ICREATe"))
        store.append_steps([StepRecord(sim, k, 0, k, float(k), 1e9 + k, 0, 0) for k in range(3)])
        store.end_session(sim)
    return Built(path, index, redone_session, stopped_session, superseded)


@pytest.fixture(scope="session")
def study_builder():
    """``build_study(path, people, simulated=...)``: the known study or a part of it."""
    return build_study


@pytest.fixture(scope="session")
def known_study(tmp_path_factory):
    """The known study's store (built once) and what the builder recorded."""
    return build_study(tmp_path_factory.mktemp("known") / "study.sqlite")


@pytest.fixture(scope="session")
def known_report(known_study, tmp_path_factory):
    """The report of the known study written to a folder (bins of 5 s)."""
    from data.analysis.report import run_analysis

    out = tmp_path_factory.mktemp("report")
    return run_analysis(known_study.path, out, bin_seconds=5.0)


# ---------------------------------------------------------------------- textbook statistics, by hand
def average_ranks(row):
    """Ranks 1..k within a row, ties given the mean of the ranks they span."""
    return [1 + sum(v < x for v in row) + (sum(v == x for v in row) - 1) / 2 for x in row]


def textbook_friedman(matrix):
    """Conover's tie-corrected Friedman statistic: (12 sum R_j^2 - 3 N^2 k (k+1)^2) / (N k (k+1) - sum(t^3-t)/(k-1))."""
    n, k = len(matrix), len(matrix[0])
    rank_rows = [average_ranks(list(row)) for row in matrix]
    sums = [sum(r[j] for r in rank_rows) for j in range(k)]
    ties = sum(t**3 - t for row in matrix for t in (list(row).count(v) for v in set(row)))
    return (12 * sum(s * s for s in sums) - 3 * n * n * k * (k + 1) ** 2) / (n * k * (k + 1) - ties / (k - 1))


def chi2_sf_df4(x):
    """Survival function of chi2 with 4 degrees of freedom: exp(-x/2) (1 + x/2)."""
    return math.exp(-x / 2) * (1 + x / 2)


def enumerated_wilcoxon(x, y):
    """(two-sided p, W+, W-) of y against x over all 2^n sign patterns of the non-zero |d| ranks."""
    d = [b - a for a, b in zip(x, y, strict=True) if b != a]
    if not d:
        return 1.0, 0.0, 0.0
    ranks = average_ranks([abs(v) for v in d])
    observed = sum(r for r, v in zip(ranks, d, strict=True) if v > 0)
    totals = [
        sum(r for r, s in zip(ranks, signs, strict=True) if s) for signs in itertools.product((0, 1), repeat=len(d))
    ]
    low = sum(t <= observed + 1e-9 for t in totals) / len(totals)
    high = sum(t >= observed - 1e-9 for t in totals) / len(totals)
    return min(1.0, 2 * min(low, high)), observed, sum(ranks) - observed


def holm_by_hand(p):
    """Holm: sorted ascending, (m - rank) p, running maximum, capped at 1."""
    order = sorted(range(len(p)), key=lambda n: p[n])
    adjusted, running = [0.0] * len(p), 0.0
    for rank, index in enumerate(order):
        running = max(running, min(1.0, (len(p) - rank) * p[index]))
        adjusted[index] = running
    return adjusted


@pytest.fixture(scope="session")
def textbook():
    """The by-hand statistics above."""
    return SimpleNamespace(
        average_ranks=average_ranks,
        friedman=textbook_friedman,
        chi2_sf_df4=chi2_sf_df4,
        wilcoxon=enumerated_wilcoxon,
        holm=holm_by_hand,
    )


@pytest.fixture(scope="session")
def formulas():
    """The known study's formulas and constants."""
    names = [
        "CONDITIONS",
        "SUS_ITEMS",
        "TLX_ITEMS",
        "ACCEPTANCE_ITEMS",
        "STEP_SECONDS",
        "EPISODE_STEPS",
        "COMPLETE",
        "STOPPED",
        "WITHDRAWN",
        "sus_answers",
        "tlx_answers",
        "acceptance_answers",
        "n_steps",
        "step_fields",
        "episode_return",
        "episode_ratios",
        "evaluation_returns",
        "cut_episode",
    ]
    return SimpleNamespace(**{name: globals()[name] for name in names})
