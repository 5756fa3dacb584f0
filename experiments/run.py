"""One simulated-teacher learning run: ``session.TeachingSession`` with a simulated teacher and clock.

The run builds the task's environment, the agent and the oracle teacher
(``session.SimulatedTeacher``: a_h for s_t, the agent's query at s_t, mistakes) from
its seed and drives the session one episode at a time; the loop itself (feedback,
one pass of Algorithm 3, the environment step, the record) is the session's, the
same as a person's in the app. The clock advances by the task's ``step_seconds``
per decision, so passive rewarding sees the same time as with a person at the
task's decision rate. An episode cut by the task's step cap gets the
``info["truncation_penalty"]`` that its environment reports (Skiing: 500 per
unpassed gate, as the game charges missed gates at the finish), so a truncated run
does not look better than a finished one.

A run has ``feedback_episodes`` teaching episodes (the teacher gives feedback,
the agent learns and updates at every episode end), then
``evaluation_episodes`` episodes of the greedy policy without feedback or
learning (``session.evaluate_policy``), whose mean return is the run's final
performance. By default the run keeps its episodes only (``session.EpisodeLog``);
``recorder`` lets a run keep every step in the study store instead
(``experiments.records.run_into_store``). Every run passes its steps through a
``session.InformativenessAudit`` (a ``session.LabelAudit``), so its result says how
many teacher and passive labels agreed with the oracle and whether the agent's
queries fell where it was wrong (``session.InformativenessReport``): the evidence
columns of the tables. A run that keeps its steps in the store keeps each step's
audit beside it (``StoreRecorder.audit_step``) and its report as an
``informativeness`` event of the session.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from common.checks import require_int, require_positive
from learner import LEARNER_PROFILES, Agent, SettingsError, get_condition, profile_settings
from session import (
    EPISODE_LOG_COLUMNS,
    EpisodeEnvironment,
    EpisodeLog,
    InformativenessAudit,
    Recorder,
    SimulatedClock,
    SimulatedTeacher,
    StoreRecorder,
    TeacherConfig,
    TeachingSession,
)
from session.clock import TIME_TOLERANCE_S
from tasks import get_task


@dataclass(frozen=True)
class RunSpec:
    """Everything that defines one learning run; a run is reproducible from it."""

    task: str
    """Task name in the registry (cartpole, skiing, pong, enduro, ...)."""
    method: str
    """Condition preset (ICREATe, HG-DAgger, D-TAMER V.3, ...)."""
    seed: int
    """Seed of the run; environment, agent and teacher seeds derive from it."""
    teacher: TeacherConfig = field(default_factory=TeacherConfig)
    """The simulated teacher's oracle variables."""
    evaluation_episodes: int = 5
    """Episodes without feedback after teaching, to measure the final policy."""
    learner_settings: tuple[tuple[str, object], ...] = ()
    """Overrides of ``learner.LearnerSettings`` as (name, value) pairs, on top of the profile's."""
    label: str = ""
    """A name for the run's row (e.g. 'table1-15')."""
    profile: str = "regularised"
    """The learner profile (``learner.LEARNER_PROFILES``): 'regularised' (the defaults) or 'expressive'."""
    decision_rate_hz: float | None = None
    """Decisions per second of the simulated clock; None: the task's ``step_seconds`` (10 per second)."""
    update_interval_s: float | None = None
    """Also update within episodes once this much clock time has passed since the last update started
    (the study's 10 s, ``session.TeachingSession.run_episode``); None: at episode ends only (Algorithm 3)."""
    teaching_seconds: float | None = None
    """Teach for this much clock time, as a study session (the episode under way is cut at the end and the
    teacher teaches throughout, whatever ``teacher.feedback_episodes`` says); None: teach
    ``teacher.feedback_episodes`` whole episodes."""

    def __post_init__(self) -> None:
        get_task(self.task)  # fail early with the list of valid tasks
        if self.profile not in LEARNER_PROFILES:
            raise SettingsError(
                f"unknown learner profile {self.profile!r}; expected one of: {', '.join(LEARNER_PROFILES)}"
            )
        condition = get_condition(self.method)
        require_int(self.seed, "seed")
        require_int(self.evaluation_episodes, "evaluation_episodes")
        for name in ("decision_rate_hz", "update_interval_s", "teaching_seconds"):
            if getattr(self, name) is not None:
                require_positive(getattr(self, name), name)
        share = self.teacher.correction_share
        if share == 1.0 and not condition.corrections:
            raise ValueError(
                f"method {self.method} learns only from evaluations, but the teacher gives 100% corrections; "
                "use a correction_share below 1 (e.g. 0 for evaluations only)"
            )
        if share == 0.0 and not condition.evaluations:
            raise ValueError(
                f"method {self.method} learns only from corrections, but the teacher gives evaluations only; "
                "use correction_share 1.0 or 0.5"
            )

    @property
    def key(self) -> str:
        """A file-name-safe identity of the run, for resuming sweeps."""
        label = self.label or f"{self.task}-{self.method}"
        return f"{label}-seed{self.seed}".replace(" ", "_").replace(".", "").replace("/", "_")


EPISODE_COLUMNS = EPISODE_LOG_COLUMNS
"""The columns of a run's per-episode records (``session.EpisodeLog``)."""

_RENAMED_COLUMNS = {
    "steps": "length",
    "queries": "queries_total",
    "uncertain_epistemic_ratio": "uncertain_ratio_epistemic",
    "uncertain_aleatoric_ratio": "uncertain_ratio_aleatoric",
    "uncertain_ratio": "uncertain_ratio_any",
}
"""Column names of results written before ``common.vocabulary.EpisodeCounts`` (read back renamed)."""


INFORMATIVENESS_EVENT = "informativeness"
"""The event kind of a stored run's ``session.InformativenessReport`` (its ``as_dict`` as the payload)."""


@dataclass(frozen=True)
class RunResult:
    """Per-episode records of a run (dicts with ``EPISODE_COLUMNS``), its spec, its label audit and its
    informativeness report."""

    spec: RunSpec
    episodes: tuple[dict, ...]
    audit: dict | None = None
    """``session.LabelTally`` and ``session.TeacherTally`` of the teaching episodes (teacher_* keys);
    None for results written before the audit existed."""
    informativeness: dict | None = None
    """``session.InformativenessReport.as_dict()`` of the teaching episodes; None for results written
    before the report existed."""

    @property
    def teaching_returns(self) -> np.ndarray:
        return np.array([e["return"] for e in self.episodes if e["teaching"]], dtype=float)

    @property
    def evaluation_returns(self) -> np.ndarray:
        return np.array([e["return"] for e in self.episodes if not e["teaching"]], dtype=float)

    def to_dict(self) -> dict:
        spec = asdict(self.spec)
        spec["learner_settings"] = [list(p) for p in self.spec.learner_settings]
        return {
            "spec": spec,
            "episodes": list(self.episodes),
            "audit": self.audit,
            "informativeness": self.informativeness,
        }

    @classmethod
    def from_dict(cls, data: dict) -> RunResult:
        spec = dict(data["spec"])
        # results written before TeacherConfig.model existed came from the stretch teacher
        spec["teacher"] = TeacherConfig(**{"model": "stretches"} | spec["teacher"])
        spec["learner_settings"] = tuple(tuple(p) for p in spec["learner_settings"])
        episodes = tuple({_RENAMED_COLUMNS.get(k, k): v for k, v in e.items()} for e in data["episodes"])
        return cls(RunSpec(**spec), episodes, data.get("audit"), data.get("informativeness"))


def task_teacher(task_name: str, **overrides) -> TeacherConfig:
    """The simulated teacher with the task's feedback rate and episodes, and any overrides."""
    task = get_task(task_name)
    settings = {"feedback_rate": task.feedback_rate, "feedback_episodes": task.feedback_episodes} | overrides
    return TeacherConfig(**settings)


def derived_seeds(seed: int) -> tuple[int, int, int]:
    """(environment, agent, teacher) seeds from the run seed, by ``SeedSequence``."""
    env_seed, agent_seed, teacher_seed = np.random.SeedSequence(seed).generate_state(3)
    return int(env_seed), int(agent_seed), int(teacher_seed)


def run_learning(
    spec: RunSpec,
    on_episode: Callable[[dict], None] | None = None,
    *,
    recorder: Callable[[Agent], Recorder] | None = None,
) -> RunResult:
    """Run ``spec`` to the end; ``on_episode`` is called with each episode's record as it ends.

    ``recorder`` (given the agent) replaces the episode log, e.g. by a ``session.StoreRecorder``
    that keeps every step; the result then holds no episode rows.
    """
    task = get_task(spec.task)
    teacher_config = spec.teacher
    if spec.teaching_seconds is not None:  # a timed session: the teacher teaches until its end
        teacher_config = replace(teacher_config, feedback_episodes=2**31 - 1)
    env_seed, agent_seed, teacher_seed = derived_seeds(spec.seed)
    environment = EpisodeEnvironment(task.make_env(seed=env_seed))
    settings = profile_settings(spec.profile, **dict(spec.learner_settings))
    agent = Agent(task.observation_shape, task.n_actions, spec.method, seed=agent_seed, **settings)
    teacher = SimulatedTeacher.for_task(teacher_config, task, np.random.default_rng(teacher_seed))
    identity = {"run": spec.key, "task": spec.task, "method": spec.method, "seed": spec.seed}
    log = EpisodeLog(identity, dataset_size=lambda: agent.dataset_size, on_episode=on_episode)
    inner = log if recorder is None else recorder(agent)
    audit = InformativenessAudit(
        inner,
        lambda: teacher.last_oracle_action,
        lambda: getattr(teacher, "last_in_region", None),  # None: a teacher without an inconsistency region
        on_step=inner.audit_step if isinstance(inner, StoreRecorder) else None,
    )
    session = TeachingSession(agent, teacher, audit, environment)
    clock = SimulatedClock(task.step_seconds if spec.decision_rate_hz is None else 1.0 / spec.decision_rate_hz)
    try:
        if spec.teaching_seconds is None:
            for _ in range(teacher_config.feedback_episodes):
                session.run_episode(clock, update_interval_s=spec.update_interval_s)
        else:
            while clock.time < spec.teaching_seconds - TIME_TOLERANCE_S:
                session.run_episode(clock, update_interval_s=spec.update_interval_s, until=spec.teaching_seconds)
        session.evaluate(spec.evaluation_episodes, task.max_episode_steps, tick=clock.tick, now=lambda: clock.time)
        report = audit.report().as_dict()
        session.recorder.event(INFORMATIVENESS_EVENT, report, now=clock.time)
        session.recorder.finish()
    finally:
        environment.close()
        agent.close()
    tally = audit.tally.as_dict() | {f"teacher_{k}": v for k, v in asdict(teacher.tally).items()}
    return RunResult(spec, tuple(log.rows), tally, report)
