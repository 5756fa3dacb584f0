"""``icreate play``: free teaching without the protocol, for pilots and demos, with the same screen and store.

One teaching session of any task with any learner condition: the same
teaching screen, keys and records as the study (steps, episodes, events, the
final evaluation), in a store of its own (``studies/play.sqlite`` by default)
under a participant id (``demo`` by default). It runs for ``--minutes``, or until
Escape is confirmed; then a summary is shown.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from app.flow import SessionFlow
from app.locations import PLAY_STORE, check_store_folder, known_names
from app.scenes.base import Scene
from app.scenes.pages import MessageScene
from app.scenes.teaching import TeachingScene
from common.vocabulary import SessionKind
from data import SessionRecord, StudyLedger, StudyStore, UnknownRecordError
from session.live.teaching import LiveSession
from study_protocol import check_config, default_config
from tasks import Task


@dataclass(frozen=True)
class PlayRequest:
    """What to teach, with which condition and seed, where to store it."""

    condition: str
    seed: int = 0
    minutes: float | None = None
    participant_id: str = "demo"
    store_path: Path = PLAY_STORE
    update_interval_s: float | None = None
    """Session seconds between the agent's updates within an episode (``TeachingPlan``); None: at episode ends."""
    learner_profile: str = field(default_factory=lambda: default_config().learner_profile)
    """The learner's settings (``learner.LEARNER_PROFILES``); by default the study's (``StudyConfig.learner_profile``)."""


def open_play_store(path: Path, task: Task, *, app_metadata: dict[str, str]) -> StudyStore:
    """The play store, created on first use (its configuration only names the study; sessions carry their task)."""
    if path.exists():
        return StudyStore.open(path)
    check_store_folder(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    config = check_config(replace(default_config(), name="icreate-play", task=task.name), str(path), **known_names())
    return StudyStore.create(path, config, metadata=app_metadata)


class PlayFlow(SessionFlow):
    """A single free teaching session, then its summary."""

    request: PlayRequest

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        """As ``SessionFlow``; the request's participant is added to the store if it is new."""
        super().__init__(*args, **kwargs)
        self.session: LiveSession | None = None
        """The teaching session, once started."""
        try:
            self.participant_id = self.store.participant(self.request.participant_id).participant_id
        except UnknownRecordError:
            ledger = StudyLedger(self.store)
            kind = "scripted" if self.settings.script is not None else "human"  # a script is never filed as a person
            added = ledger.add_participant(self.request.participant_id, kind=kind, wall_time=self.wall_time())
            self.participant_id = added.participant_id

    def first_scene(self) -> Scene:
        rate = self.settings.live.decision_rate_hz or self.task.decision_rate_hz
        request = self.request
        plan = self.teaching_plan(
            request.condition,
            request.seed,
            request.minutes,
            rate,
            update_interval_s=request.update_interval_s,
            learner_profile=request.learner_profile,
        )
        session_id = self.store.start_session(
            SessionRecord(
                participant_id=self.participant_id,
                kind=SessionKind.TEACHING,
                task=self.task.name,
                started_wall=self.wall_time(),
                condition=plan.condition,
                seed=plan.seed,
                settings={"mode": "play", "learner_profile": request.learner_profile, **plan.record()},
            )
        )
        scene = self.teaching_scene(
            plan, session_id, f"Free teaching: {plan.condition} on {self.task.name}", free_play=True
        )
        self.session = scene.session
        return scene

    def next_scene(self, finished: Scene) -> Scene | None:
        finished.exit("done")
        if isinstance(finished, TeachingScene):
            s = finished.session
            counts = s.counts
            returns = ", ".join(f"{r:.0f}" for r in s.returns[-8:]) or "none finished"
            evaluation = ", ".join(f"{e.episode_return:.0f}" for e in s.evaluation) or "none"
            body = (
                f"{len(s.returns)} episodes in {s.time / 60:.1f} min. Returns (last 8): {returns}. "
                f"Final policy without feedback: {evaluation}.\n\n"
                f"Feedback: {counts.corrections} corrections, {counts.rewards} rewards, {counts.punishments} "
                f"punishments, {counts.passive_rewards} passive rewards; {counts.queries} queries.\n\n"
                f"Stored as session {self.session_id} in {self.store.path}."
            )
            return MessageScene(self.ctx, "Session finished", body, name="play-summary")
        return None

    def close_detail(self, scene: Scene) -> str:
        return "The session recorded so far is kept (closed as interrupted)."

    def shutdown(self, scene: Scene | None, reason: str) -> None:
        try:
            if scene is not None:
                scene.exit(reason)
            if not self.store.closed and self.store.fault is None:  # after a fault nothing more can be stored
                self.log("app_exit", {"reason": reason})
        finally:
            if not self.store.closed:
                self.store.close()
