"""The Ray backend gives the same results as local workers (needs the optional extra 'ray')."""

import pytest

from experiments.run import RunSpec, task_teacher
from experiments.sweep import run_sweep

ray = pytest.importorskip("ray")


@pytest.mark.slow
def test_ray_results_equal_local_results(tmp_path):
    specs = [
        RunSpec(
            "cartpole",
            "ICREATe",
            s,
            task_teacher("cartpole", feedback_episodes=2),
            1,
            (("episode_update_steps", 10),),
            "ray",
        )
        for s in range(2)
    ]
    local = run_sweep(specs, tmp_path / "local", workers=1, progress=False)
    try:
        remote = run_sweep(specs, tmp_path / "ray", ray_address="local", progress=False)
    finally:
        ray.shutdown()
    assert remote == local
