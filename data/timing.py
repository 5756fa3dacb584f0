"""The pace each stored session kept: its frame timing and trainer faults, and the sessions an experimenter should judge.

A live teaching session stores a ``frame_timing`` event when it ends or is interrupted
(``session.live.frame_timing``: frames shown, deadlines missed, the longest frame, a
histogram of frame intervals, whether the study's frame budget held, the seconds it
waited for the learner, the decision rate achieved) and a ``trainer_fault`` event for
every update its trainer process lost. ``session_timings`` reads them back, one
``SessionTiming`` per session; a session is *flagged* when its timing fell outside the
budget or its trainer failed, so that ``icreate participants`` and the analysis report
can list it for the experimenter to judge (the data are kept either way).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

from data.store import StudyStore


@dataclass(frozen=True, slots=True)
class SessionTiming:
    """One session's pace, as stored with its end."""

    participant_id: str
    session_id: int
    condition: str | None
    frames: int
    missed_share: float
    longest_frame_s: float
    within_budget: bool
    decision_rate_hz: float | None
    planned_decision_rate_hz: float | None
    learner_wait_s: float
    trainer_faults: int

    @property
    def flagged(self) -> bool:
        """Outside the frame budget, or an update lost to the trainer process."""
        return not self.within_budget or self.trainer_faults > 0

    def describe(self) -> str:
        """One line for the experimenter, e.g. "P001 session 3 (EQ): 4.10% of 36,000 frames late, longest 0.350 s"."""
        rate = ""
        if self.decision_rate_hz is not None and self.planned_decision_rate_hz:
            rate = f", {self.decision_rate_hz:g} of {self.planned_decision_rate_hz:g} decisions/s"
        faults = f", {self.trainer_faults} trainer fault(s)" if self.trainer_faults else ""
        condition = f" ({self.condition})" if self.condition else ""
        return (
            f"{self.participant_id} session {self.session_id}{condition}: {100 * self.missed_share:.2f}% of "
            f"{self.frames:,} frames late, longest {self.longest_frame_s:.3f} s, waited {self.learner_wait_s:g} s "
            f"for the learner{rate}{faults}"
        )


def session_timings(store: StudyStore) -> tuple[SessionTiming, ...]:
    """Every session with a stored ``frame_timing`` (the last one it stored), in session order."""
    faults = Counter(e.session_id for e in store.events(kind="trainer_fault") if e.session_id is not None)
    last = {e.session_id: e for e in store.events(kind="frame_timing") if e.session_id is not None}
    sessions = {s.session_id: s for s in store.sessions()}
    timings = []
    for session_id in sorted(last):
        event, session = last[session_id], sessions[session_id]
        p = event.payload
        timings.append(
            SessionTiming(
                session.participant_id,
                int(session_id),
                session.condition,
                int(p.get("frames", 0)),
                float(p.get("missed_share", 0.0)),
                float(p.get("longest_frame_s", 0.0)),
                bool(p.get("within_budget", True)),
                None if p.get("decision_rate_hz") is None else float(p["decision_rate_hz"]),
                None if p.get("planned_decision_rate_hz") is None else float(p["planned_decision_rate_hz"]),
                float(p.get("learner_wait_s", 0.0)),
                faults.get(session_id, 0),
            )
        )
    return tuple(timings)


def flagged_sessions(store: StudyStore) -> tuple[SessionTiming, ...]:
    """The sessions whose pace an experimenter should judge (``SessionTiming.flagged``)."""
    return tuple(t for t in session_timings(store) if t.flagged)


def format_flagged(timings: Sequence[SessionTiming]) -> str:
    """The flagged sessions as lines under a heading ("" when there are none)."""
    if not timings:
        return ""
    return "\n".join(
        ["sessions outside the frame budget or with trainer faults (judge whether to keep them):"]
        + [f"  {t.describe()}" for t in timings]
    )
