"""Maze rollouts (open loop, closed loop, re-planning), reference policies and scores."""

from __future__ import annotations

import numpy as np
import pytest

from hdbench.families.base import EvalSpec, normalized_score
from hdbench.families.maze.controllers import (
    ExpertPolicy,
    RandomPolicy,
    StraightToGoalPolicy,
    follow_plan,
)
from hdbench.families.maze.env import MAZES, MazeBatch
from hdbench.families.maze.references import (
    REF_SEED,
    ReferenceScores,
    compute_reference_scores,
    reference_table,
)
from hdbench.families.maze.rollout import rollout
from hdbench.planners.interfaces import Policy

CLOSED = EvalSpec(mode="closed")

UMAZE = MAZES["umaze"]
N = 20


@pytest.fixture(scope="module")
def refs() -> ReferenceScores:
    return compute_reference_scores(UMAZE, n_episodes=N)


@pytest.mark.slow
def test_expert_reaches_goal_and_scores_100_by_construction(refs: ReferenceScores) -> None:
    recs = rollout(
        ExpertPolicy(UMAZE),
        UMAZE,
        N,
        seed=REF_SEED,
        protocol=CLOSED,
        own_ref=refs.for_task("maze2d"),
    )
    assert np.mean([r["reached"] for r in recs]) >= 0.95
    # hdbench's own scale: the expert's returns under the env's 0.45 reward are its maximum.
    assert np.mean([r["score_own"] for r in recs]) == pytest.approx(100.0)
    # Multi2D: a random goal cell per episode, and the expert still gets there.
    multi = rollout(ExpertPolicy(UMAZE), UMAZE, N, seed=7, multi_goal=True, protocol=CLOSED)
    assert np.mean([r["reached"] for r in multi]) >= 0.95
    assert len({(round(r["goal_x"]), round(r["goal_y"])) for r in multi}) > 1


@pytest.mark.slow
def test_random_scores_near_zero(refs: ReferenceScores) -> None:
    recs = rollout(
        RandomPolicy(seed=5), UMAZE, N, seed=123, protocol=CLOSED, own_ref=refs.for_task("maze2d")
    )
    assert abs(np.mean([r["score_own"] for r in recs])) < 15.0
    assert refs.maze2d_max > refs.maze2d_min + 100


@pytest.mark.slow
def test_records_are_reproducible_and_complete() -> None:
    refs = dict(ref=(0.0, 300.0), own_ref=(0.0, 300.0))
    a = rollout(StraightToGoalPolicy(), UMAZE, 6, seed=11, protocol=CLOSED, **refs)
    b = rollout(StraightToGoalPolicy(), UMAZE, 6, seed=11, protocol=CLOSED, max_envs=4, **refs)
    assert a == b  # chunking changes nothing
    for i, r in enumerate(a):
        assert r["episode"] == i and r["eval_episode_seed"] == 11 + i
        assert (r["first_goal_step"] >= 0) == r["reached"]
        assert 0 <= r["return"] <= UMAZE.max_steps - max(r["first_goal_step"], 0)
        assert r["length"] == UMAZE.max_steps
        np.testing.assert_allclose(
            [r["goal_x"], r["goal_y"]], UMAZE.cell_to_xy(UMAZE.goal_cell), atol=0.25
        )


class _PlanFromExpert:
    """Open-loop planner whose plans are the expert's own trajectories (from the same seeds)."""

    def __init__(self, seed: int, n: int) -> None:
        self.calls: list[int] = []
        batch = MazeBatch(UMAZE, n)
        obs, goals = batch.reset(seed + np.arange(n))
        expert = ExpertPolicy(UMAZE)
        traj = [obs]
        for _ in range(120):
            obs, _, _ = batch.step(expert.act(obs, goals))
            traj.append(obs)
        self.traj = np.stack(traj, axis=1)

    def plan(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        self.calls.append(len(starts))
        np.testing.assert_allclose(starts, self.traj[:, 0])
        return self.traj

    def act(self, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
        raise AssertionError("open loop must not call act")


@pytest.mark.slow
def test_open_loop_plans_once_and_follows_the_plan() -> None:
    planner = _PlanFromExpert(seed=40, n=10)
    assert isinstance(planner, Policy)
    recs = rollout(planner, UMAZE, 10, seed=40, protocol=EvalSpec(mode="open"), max_envs=4)
    assert planner.calls == [10]  # one batched call for all episodes, across env chunks
    assert np.mean([r["reached"] for r in recs]) >= 0.9


class _CountingPlanner:
    def __init__(self) -> None:
        self.calls = 0

    def plan(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        self.calls += 1
        plan = np.zeros((len(starts), 5, 4))
        plan[:, :, :2] = goals[:, None, :2]
        return plan

    def act(self, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
        raise AssertionError


# U-Maze episodes are 300 steps: plans at steps 0, 50, ..., 250; 0, 70, ..., 280 (the last
# interval cut short still plans); once, at step 0, when the interval outlasts the episode.
@pytest.mark.parametrize(("every", "calls"), [(50, 6), (70, 5), (1000, 1)])
def test_replan_every_n_steps(every: int, calls: int) -> None:
    assert UMAZE.max_steps == 300
    planner = _CountingPlanner()
    rollout(planner, UMAZE, 3, seed=0, protocol=EvalSpec(mode="closed", replan_every=every))
    assert planner.calls == calls


def test_follow_plan_is_diffusers_controller() -> None:
    obs = np.array([[0.0, 0.0, 0.5, -0.5]])
    wp = np.array([[0.3, 0.1, 0.0, 0.0]])
    np.testing.assert_allclose(follow_plan(obs, wp), [[-0.2, 0.6]])
    np.testing.assert_allclose(follow_plan(obs, wp * 10), [[1.0, 1.0]])


@pytest.mark.slow
def test_straight_to_goal_between_random_and_expert(refs: ReferenceScores) -> None:
    ref = refs.for_task("maze2d")
    straight = rollout(StraightToGoalPolicy(), UMAZE, N, seed=300, protocol=CLOSED, own_ref=ref)
    expert = rollout(ExpertPolicy(UMAZE), UMAZE, N, seed=300, protocol=CLOSED, own_ref=ref)
    mean = lambda recs: np.mean([r["score_own"] for r in recs])  # noqa: E731
    assert 0 < mean(straight) < mean(expert)


def test_normalized_score() -> None:
    assert normalized_score(10.0, 10.0, 30.0) == 0.0
    assert normalized_score(30.0, 10.0, 30.0) == 100.0
    np.testing.assert_allclose(normalized_score(np.array([20.0, 40.0]), 10.0, 30.0), [50, 150])


@pytest.mark.slow
def test_reference_table_shows_ours_beside_d4rls(refs: ReferenceScores) -> None:
    table = reference_table({"umaze": refs})
    assert "161.86" in table and f"{refs.maze2d_max:.2f}" in table and "0.45" in table


@pytest.mark.slow
def test_returns_count_d4rls_radius_and_the_envs_radius_apart() -> None:
    """`return` counts steps within D4RL's 0.5 of the goal, `return_own` within the env's 0.45;
    the 0.5 disc holds the 0.45 one, and a policy that stops at the goal's rim earns the
    difference."""
    recs = rollout(ExpertPolicy(UMAZE), UMAZE, 10, seed=5, protocol=CLOSED, ref=UMAZE.d4rl_ref)
    for r in recs:
        assert r["return"] >= r["return_own"]
        assert r["score"] == pytest.approx(float(normalized_score(r["return"], *UMAZE.d4rl_ref)))

    class RimPolicy:
        """Drives to a point 0.48 from the goal and brakes there."""

        def plan(self, starts, goals):
            raise NotImplementedError

        def act(self, obs, goals):
            target = goals[:, :2] + np.array([0.48, 0.0])
            return np.clip(10 * (target - obs[:, :2]) - 2 * obs[:, 2:4], -1, 1)

    batch = MazeBatch(UMAZE, 1)
    obs, goals = batch.reset(np.array([0]))
    # Start the rim test at the goal cell (the env's reset places it elsewhere).
    rows = []
    for _ in range(200):
        action = RimPolicy().act(obs, np.concatenate([goals, np.zeros((1, 2))], 1))
        obs, own, _ = batch.step(action)
        rows.append((batch.d4rl_rewards(obs)[0], own[0], np.linalg.norm(obs[0, :2] - goals[0])))
    d4rl, own, dist = map(np.array, zip(*rows, strict=True))
    rim = (dist > 0.45) & (dist <= 0.5)
    assert rim.sum() > 20, "the policy holds the rim"
    assert (d4rl[rim] == 1).all() and (own[rim] == 0).all()


class _TerminatingBatch(MazeBatch):
    """A maze whose episode 0 terminates after 10 steps (PointMaze itself never terminates)."""

    def reset(self, seeds):
        self.t = 0
        return super().reset(seeds)

    def step(self, actions, active=None):
        obs, rewards, terminated = super().step(actions, active)
        self.t += 1
        rewards = np.ones_like(rewards) * (active if active is not None else 1)
        if self.t >= 10:
            terminated[0] = True
        return obs, rewards, terminated


def test_a_terminated_episode_stops_and_earns_nothing_more() -> None:
    batch = _TerminatingBatch(UMAZE, 3)
    rows = rollout(StraightToGoalPolicy(), UMAZE, 3, seed=0, protocol=CLOSED, batch=batch)
    assert [r["length"] for r in rows] == [10, UMAZE.max_steps, UMAZE.max_steps]
    assert [r["return_own"] for r in rows] == [10.0, UMAZE.max_steps, UMAZE.max_steps]
    assert rows[0]["return"] <= 10


def test_max_steps_shortens_episodes() -> None:
    rows = rollout(
        StraightToGoalPolicy(), UMAZE, 2, seed=0, protocol=EvalSpec(mode="closed", max_steps=25)
    )
    assert [r["length"] for r in rows] == [25, 25]
    assert all(r["return"] <= 25 for r in rows)
