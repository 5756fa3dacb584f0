"""One simulated-teacher learning run: the loop of DESIGN.md with a simulated teacher and clock.

Per step: the oracle's action a_h for s_t, the agent's query at s_t
(``agent.predict``), the teacher's feedback (``learner.teacher``), one pass of
Algorithm 3 (``agent.step``), the environment step with the executed action.
The clock advances by the task's ``step_seconds`` per decision, so passive
rewarding sees the same time as with a person at the task's decision rate.
An episode cut by the task's step cap gets the ``info["truncation_penalty"]``
that its environment reports (Skiing: 500 per unpassed gate, as the game
charges missed gates at the finish), so a truncated run does not look better
than a finished one.

A run has ``feedback_episodes`` teaching episodes (the teacher gives feedback,
the agent learns and updates at every episode end), then
``evaluation_episodes`` episodes of the greedy policy without feedback or
learning, whose mean return is the run's final performance.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np

from learner import Agent, SimulatedTeacher, TeacherConfig, TeacherObservation, get_condition
from tasks import get_task, unfinished_episode_penalty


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
    """Overrides of ``learner.LearnerSettings`` as (name, value) pairs."""
    label: str = ""
    """A name for the run's row (e.g. 'table1-15')."""

    def __post_init__(self) -> None:
        get_task(self.task)  # fail early with the list of valid tasks
        condition = get_condition(self.method)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be an int >= 0, got {self.seed!r}")
        if self.evaluation_episodes < 0:
            raise ValueError(f"evaluation_episodes must be >= 0, got {self.evaluation_episodes}")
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


EPISODE_COLUMNS = (
    "run",
    "task",
    "method",
    "seed",
    "episode",
    "teaching",
    "return",
    "steps",
    "corrections",
    "rewards",
    "punishments",
    "passive_rewards",
    "queries",
    "queries_epistemic",
    "queries_aleatoric",
    "uncertain_epistemic_ratio",
    "uncertain_aleatoric_ratio",
    "uncertain_ratio",
    "dataset_size",
    "sim_seconds",
)


@dataclass(frozen=True)
class RunResult:
    """Per-episode records of a run (dicts with ``EPISODE_COLUMNS``) and its spec."""

    spec: RunSpec
    episodes: tuple[dict, ...]

    @property
    def teaching_returns(self) -> np.ndarray:
        return np.array([e["return"] for e in self.episodes if e["teaching"]], dtype=float)

    @property
    def evaluation_returns(self) -> np.ndarray:
        return np.array([e["return"] for e in self.episodes if not e["teaching"]], dtype=float)

    def to_dict(self) -> dict:
        spec = asdict(self.spec)
        spec["learner_settings"] = [list(p) for p in self.spec.learner_settings]
        return {"spec": spec, "episodes": list(self.episodes)}

    @classmethod
    def from_dict(cls, data: dict) -> RunResult:
        spec = dict(data["spec"])
        spec["teacher"] = TeacherConfig(**spec["teacher"])
        spec["learner_settings"] = tuple(tuple(p) for p in spec["learner_settings"])
        return cls(RunSpec(**spec), tuple(data["episodes"]))


def task_teacher(task_name: str, **overrides) -> TeacherConfig:
    """The simulated teacher with the task's feedback rate and episodes, and any overrides."""
    task = get_task(task_name)
    settings = {"feedback_rate": task.feedback_rate, "feedback_episodes": task.feedback_episodes} | overrides
    return TeacherConfig(**settings)


def derived_seeds(seed: int) -> tuple[int, int, int]:
    """(environment, agent, teacher) seeds from the run seed, by ``SeedSequence``."""
    env_seed, agent_seed, teacher_seed = np.random.SeedSequence(seed).generate_state(3)
    return int(env_seed), int(agent_seed), int(teacher_seed)


def run_learning(spec: RunSpec, on_episode: Callable[[dict], None] | None = None) -> RunResult:
    """Run ``spec`` to the end; ``on_episode`` is called with each episode's record as it ends."""
    task = get_task(spec.task)
    teacher_config = spec.teacher
    env_seed, agent_seed, teacher_seed = derived_seeds(spec.seed)
    env = task.make_env(seed=env_seed)
    oracle = task.make_oracle()
    agent = Agent(task.observation_shape, task.n_actions, spec.method, seed=agent_seed, **dict(spec.learner_settings))
    teacher = SimulatedTeacher(teacher_config, task.n_actions, np.random.default_rng(teacher_seed))
    now = 0.0
    records = []
    total = teacher_config.feedback_episodes + spec.evaluation_episodes
    try:
        for episode in range(total):
            teaching = episode < teacher_config.feedback_episodes
            obs, _ = env.reset()
            oracle.reset(env)
            previous_oracle = previous_action = None
            episode_return, steps, done = 0.0, 0, False
            while not done:
                oracle_action = oracle.act(env, obs)
                if teaching:
                    prediction = agent.predict(obs)
                    feedback = teacher.feedback(
                        TeacherObservation(
                            oracle_action,
                            prediction.query.query,
                            prediction.query.aleatoric,
                            previous_oracle,
                            previous_action,
                        )
                    )
                    action = agent.step(obs, feedback, now).action
                else:
                    action = agent.predict(obs).policy_action
                obs, reward, terminated, truncated, info = env.step(action)
                oracle.observe(action)
                previous_oracle, previous_action = oracle_action, action
                episode_return += float(reward)
                steps += 1
                now += task.step_seconds
                done = terminated or truncated
            episode_return += unfinished_episode_penalty(terminated, info)  # e.g. Skiing's unpassed gates
            record = {
                "run": spec.key,
                "task": spec.task,
                "method": spec.method,
                "seed": spec.seed,
                "episode": episode,
                "teaching": teaching,
                "return": episode_return,
                "steps": steps,
                "sim_seconds": now,
            }
            if teaching:
                summary = agent.end_episode()
                teacher.end_episode()
                record |= {
                    "corrections": summary.corrections,
                    "rewards": summary.rewards,
                    "punishments": summary.punishments,
                    "passive_rewards": summary.passive_rewards,
                    "queries": summary.queries,
                    "queries_epistemic": summary.queries_epistemic,
                    "queries_aleatoric": summary.queries_aleatoric,
                    "uncertain_epistemic_ratio": summary.uncertain_epistemic_ratio,
                    "uncertain_aleatoric_ratio": summary.uncertain_aleatoric_ratio,
                    "uncertain_ratio": summary.uncertain_ratio,
                    "dataset_size": summary.dataset_size,
                }
            else:
                record |= {c: 0 for c in EPISODE_COLUMNS if c not in record}
                record["dataset_size"] = agent.dataset_size
            records.append(record)
            if on_episode is not None:
                on_episode(record)
    finally:
        env.close()
        agent.close()
    return RunResult(spec, tuple(records))
