"""How well a plain MLP imitates a Pong expert from clean labels, offline (a check, not a test).

Usage: ``python bench/pong_imitation.py [--expert oracle|markov] [--steps N] [--seed S]
[--epochs E] [--play G] [--imitator-games G]``

The expert plays Pong (the `pong` task: RAM, frameskip 4, sticky actions 0.25) for N
decisions; an MLP (inputs -> 256 -> 256 -> 3 classes: keep still, up, down) is trained
on the first 80% of its (RAM, action) pairs with Adam and tested on the last 20% (later
steps of the same games), for five inputs: the RAM bytes / 255 (what the learner sees),
the bytes read as signed numbers / 128 (the velocities are int8), two consecutive RAM
frames, the 128 bytes standardised (per byte, with the training part's mean and standard
deviation), and six decoded bytes standardised (`tasks.pong.decoded_observation`: player
and opponent paddle y, ball x and y, the two ball velocities as int8; the `pong_decoded`
task's observation). It prints the expert's action shares, train and held-out agreement
and the held-out recall of each class. With ``--play G`` it first plays G games with the
expert and prints their returns; with ``--imitator-games G`` each trained MLP then plays G
games itself (greedy, from the task's environment with another seed) and its returns are
printed.

Experts: ``oracle`` is the `pong` task's `PongOracle` (stateful: it tracks the paddle's
hidden position); ``markov`` is `tasks.pong.PongMarkovOracle` (the `pong_decoded` task's
expert), a rule of one RAM frame: move the drawn paddle towards where the ball will meet
it (with wall bounces), keep still within a dead band of 8. Not a test: the numbers depend
on the seed and on how many games the steps cover.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402  (after the thread setting)
import torch  # noqa: E402

from tasks import get_task  # noqa: E402
from tasks.pong import DOWN, NOOP, UP, decoded_observation  # noqa: E402

CLASS_OF_ACTION = {NOOP: 0, UP: 1, DOWN: 2}
"""The experts choose only these three actions; class 0 keep still, 1 up, 2 down."""
CLASS_NAMES = ("keep still", "up", "down")
ACTION_OF_CLASS = {c: a for a, c in CLASS_OF_ACTION.items()}


def make_expert(name: str):
    if name == "oracle":
        return get_task("pong").make_oracle()
    if name == "markov":
        return get_task("pong_decoded").make_oracle()
    raise SystemExit(f"expected --expert oracle or markov, got {name!r}")


def expert_episode(env, expert, observation):
    """(observation, action, reward) of each decision the expert makes from `observation` to the episode's end."""
    expert.reset(env)
    done = False
    while not done:
        action = expert.act(env, observation)
        expert.observe(action)
        following, reward, terminated, truncated, _ = env.step(action)
        yield observation, action, float(reward)
        observation, done = following, terminated or truncated


def play(expert_name: str, games: int, seed: int) -> list[float]:
    """Returns of `games` games played by the expert alone."""
    env = get_task("pong").make_env(seed=seed)
    expert = make_expert(expert_name)
    try:
        return [
            sum(reward for _, _, reward in expert_episode(env, expert, env.reset(seed=seed + game)[0]))
            for game in range(games)
        ]
    finally:
        env.close()


def collect(expert_name: str, steps: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(RAM frames, previous RAM frames, action classes, games begun) of `steps` expert decisions."""
    env = get_task("pong").make_env(seed=seed)
    expert = make_expert(expert_name)
    frames, previous, classes = [], [], []
    games = 0
    try:
        while len(frames) < steps:
            start, _ = env.reset(seed=seed) if games == 0 else env.reset()
            games += 1
            last = start.copy()
            for observation, action, _ in expert_episode(env, expert, start):
                if action not in CLASS_OF_ACTION:
                    raise RuntimeError(
                        f"the {expert_name} expert chose action {action}; expected one of {sorted(CLASS_OF_ACTION)}"
                    )
                frames.append(observation.copy())
                previous.append(last)
                classes.append(CLASS_OF_ACTION[action])
                last = observation.copy()
                if len(frames) == steps:
                    break
    finally:
        env.close()
    return np.asarray(frames, np.uint8), np.asarray(previous, np.uint8), np.asarray(classes), games


INPUTS = {
    "RAM / 255": (lambda now, before: now / 255.0, False),
    "RAM as signed bytes / 128": (lambda now, before: now.view(np.int8) / 128.0, False),
    "two RAM frames / 255": (lambda now, before: np.hstack([now, before]) / 255.0, False),
    "RAM standardised": (lambda now, before: now.astype(np.float64), True),
    "six decoded bytes, std.": (lambda now, before: decoded_observation(now).astype(np.float64), True),
}
"""Input name -> (features of (RAM frames, previous RAM frames), whether `imitate` z-scores them)."""


class Imitator:
    """The trained MLP as a greedy policy over the rows of one input."""

    def __init__(self, net: torch.nn.Module, mean: np.ndarray, scale: np.ndarray) -> None:
        self.net, self.mean, self.scale = net, mean, scale

    def classes(self, inputs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            x = torch.from_numpy(((inputs - self.mean) / self.scale).astype(np.float32))
            return self.net(x).argmax(dim=1).numpy()


def imitate(
    inputs: np.ndarray, classes: np.ndarray, epochs: int, seed: int, *, standardise: bool = False
) -> tuple[float, float, list[float], Imitator]:
    """Train on the first 80%, test on the rest: (train agreement, held-out agreement, held-out recall per
    class, the trained policy). ``standardise`` z-scores each input with the training part's statistics."""
    torch.manual_seed(seed)
    cut = int(0.8 * len(inputs))
    mean, scale = np.zeros(inputs.shape[1]), np.ones(inputs.shape[1])
    if standardise:
        mean, scale = inputs[:cut].mean(axis=0), inputs[:cut].std(axis=0)
        scale[scale == 0] = 1.0
    x = torch.from_numpy(((inputs - mean) / scale).astype(np.float32))
    y = torch.from_numpy(classes)
    net = torch.nn.Sequential(
        torch.nn.Linear(inputs.shape[1], 256),
        torch.nn.ReLU(),
        torch.nn.Linear(256, 256),
        torch.nn.ReLU(),
        torch.nn.Linear(256, len(CLASS_NAMES)),
    )
    optimiser = torch.optim.Adam(net.parameters(), lr=1e-3)
    for _ in range(epochs):
        order = torch.randperm(cut)
        for start in range(0, cut, 256):
            batch = order[start : start + 256]
            loss = torch.nn.functional.cross_entropy(net(x[batch]), y[batch])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
    with torch.no_grad():
        predicted = net(x).argmax(dim=1)
    right = predicted == y
    held_out, truth = predicted[cut:], y[cut:]
    recall = [float(((held_out == c) & (truth == c)).sum()) / max(int((truth == c).sum()), 1) for c in range(3)]
    return float(right[:cut].float().mean()), float(right[cut:].float().mean()), recall, Imitator(net, mean, scale)


def play_imitator(imitator: Imitator, features, games: int, seed: int) -> list[tuple[float, int]]:
    """(return, decisions) of `games` greedy games of `imitator` over `features(now, before)` of the RAM frames."""
    env = get_task("pong").make_env(seed=seed)
    outcomes = []
    try:
        for game in range(games):
            observation, _ = env.reset(seed=seed + game)
            before, total, decisions, done = observation.copy(), 0.0, 0, False
            while not done:
                row = features(observation[None, :], before[None, :])
                before = observation.copy()
                action = ACTION_OF_CLASS[int(imitator.classes(row)[0])]
                observation, reward, terminated, truncated, _ = env.step(action)
                total, decisions, done = total + float(reward), decisions + 1, terminated or truncated
            outcomes.append((total, decisions))
    finally:
        env.close()
    return outcomes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--expert", default="oracle", choices=("oracle", "markov"))
    parser.add_argument("--steps", type=int, default=40_000)
    parser.add_argument("--seed", type=int, default=123)
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--play", type=int, default=0, help="games to play with the expert first (prints returns)")
    parser.add_argument(
        "--imitator-games", type=int, default=0, help="games each trained MLP plays greedily (prints returns)"
    )
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.play:
        print(f"{args.expert} expert, {args.play} games: returns {play(args.expert, args.play, args.seed)}")
    start = time.perf_counter()
    frames, previous, classes, games = collect(args.expert, args.steps, args.seed)
    shares = np.bincount(classes, minlength=3) / len(classes)
    print(
        f"{args.expert} expert: {len(classes)} decisions in {games} game(s), {time.perf_counter() - start:.0f} s; "
        + ", ".join(f"{name} {share:.1%}" for name, share in zip(CLASS_NAMES, shares, strict=True))
    )
    for name, (features, standardise) in INPUTS.items():
        train, held_out, recall, imitator = imitate(
            features(frames, previous), classes, args.epochs, args.seed, standardise=standardise
        )
        per_class = ", ".join(f"{c} {r:.0%}" for c, r in zip(CLASS_NAMES, recall, strict=True))
        line = f"{name:26s} train {train:.1%}  held-out {held_out:.1%}  held-out recall: {per_class}"
        if args.imitator_games:
            outcomes = play_imitator(imitator, features, args.imitator_games, args.seed + 1000)
            line += "  games: " + ", ".join(f"{r:+.0f} ({n} decisions)" for r, n in outcomes)
        print(line, flush=True)


if __name__ == "__main__":
    main()
