"""Trajectories, quadrature accuracy against dense references, and the work–energy identity."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import trapezoid

from baseplace import Criterion, Move, Task, load_robot
from baseplace.evaluate import evaluate
from baseplace.kernels import scores
from baseplace.kernels.criteria import joint_criteria, piece_times
from baseplace.kernels.quadrature import chebyshev_rule
from baseplace.kernels.trajectories import (
    QUADRATURE_NODES,
    breakpoints,
    peak_rate_factor,
    sample_pieces,
    sample_trajectory,
)

PROFILES = ["cubic", "quintic", "trapezoidal"]


def test_cubic_is_the_papers_polynomial_with_corrected_eq4() -> None:
    """Solve Eq. (4) (corrected) as a linear system and compare with the sampled profile."""
    q0, q1, tf = np.array([0.3, -1.0]), np.array([1.7, 2.0]), 1.3
    t = np.linspace(0, tf, 11)
    q, qd, qdd = sample_trajectory("cubic", q0, q1, tf, t)
    for j in range(2):
        system = np.array([[0, 0, 0, 1], [0, 0, 1, 0], [tf**3, tf**2, tf, 1], [3 * tf**2, 2 * tf, 1, 0]])
        c3, c2, c1, c0 = np.linalg.solve(system, [q0[j], 0.0, q1[j], 0.0])
        np.testing.assert_allclose(q[:, j], c3 * t**3 + c2 * t**2 + c1 * t + c0, atol=1e-12)
        np.testing.assert_allclose(qd[:, j], 3 * c3 * t**2 + 2 * c2 * t + c1, atol=1e-12)
        np.testing.assert_allclose(qdd[:, j], 6 * c3 * t + 2 * c2, atol=1e-12)


@pytest.mark.parametrize("profile", PROFILES)
def test_profiles_are_rest_to_rest_and_consistent(profile: str) -> None:
    q0, q1, tf = np.array([0.2]), np.array([1.4]), 2.0
    t = np.linspace(0, tf, 20001)
    q, qd, qdd = sample_trajectory(profile, q0, q1, tf, t)
    np.testing.assert_allclose(q[[0, -1], 0], [0.2, 1.4], atol=1e-12)
    np.testing.assert_allclose(qd[[0, -1], 0], [0.0, 0.0], atol=1e-12)
    # rates integrate to positions and accelerations to rates
    np.testing.assert_allclose(trapezoid(qd[:, 0], t), 1.2, rtol=1e-7)
    np.testing.assert_allclose(np.gradient(q[:, 0], t)[1:-1], qd[1:-1, 0], atol=1e-4)  # kinks
    np.testing.assert_allclose(np.abs(qd).max(), peak_rate_factor(profile) * 1.2 / tf, rtol=1e-6)


def dense_reference(profile: str, q0: np.ndarray, q1: np.ndarray, tf: float, samples: int = 100_001):
    """Work and peak torque from inverse dynamics on a dense uniform grid per smooth piece
    (trapezoid rule, error ~1e-10 here)."""
    arm = load_robot("paper-arm")
    cuts = breakpoints(profile) * tf
    t = np.stack([np.linspace(a, b, samples) for a, b in zip(cuts[:-1], cuts[1:], strict=True)])
    q, qd, qdd = sample_pieces(profile, q0, q1, tf, t)
    tau = arm.inverse_dynamics(q, qd, qdd).reshape(*t.shape, 6)
    power = tau * qd.reshape(*t.shape, 6)
    signed = sum(trapezoid(power[p], t[p], axis=0) for p in range(len(t)))
    absolute = sum(trapezoid(np.abs(power[p]), t[p], axis=0) for p in range(len(t)))
    return signed, absolute, np.abs(tau).max(axis=(0, 1))


@pytest.mark.parametrize("profile", PROFILES)
def test_quadrature_converges_to_dense_reference(profile: str) -> None:
    arm = load_robot("paper-arm")
    q0 = np.array([0.4, 1.2, -0.3, 0, 0, 0])
    q1 = np.array([-2.6, -0.4, 2.5, 0, 0, 0])  # large, fast moves on every loaded joint
    tf = 0.8
    signed_ref, absolute_ref, peak_ref = dense_reference(profile, q0, q1, tf)
    scale = np.abs(signed_ref[:3]).max()
    errors = []
    default = QUADRATURE_NODES[profile]
    for n_nodes in (9, 13, default):
        rule = chebyshev_rule(n_nodes)
        cuts = breakpoints(profile) * tf
        times = piece_times(cuts, rule)
        q, qd, qdd = sample_pieces(profile, q0, q1, tf, times)
        tau = arm.inverse_dynamics(q, qd, qdd)
        shape = (*times.shape, 6)
        crit = joint_criteria(tau.reshape(shape), qd.reshape(shape), np.diff(cuts), rule)
        errors.append(np.abs(crit.signed_work_j - signed_ref)[:3].max() / scale)
        if n_nodes == default:
            assert errors[-1] < 1e-9
            np.testing.assert_allclose(crit.absolute_work_j[:3], absolute_ref[:3], rtol=1e-6)
            np.testing.assert_allclose(crit.peak_torque_nm[:3], peak_ref[:3], rtol=1e-4)
    assert errors[2] < errors[0]  # more nodes, smaller error


def potential_energy(arm, q: np.ndarray) -> float:
    kin = arm.forward_kinematics(q)
    com_world = np.einsum("nij,nj->ni", kin.frames[:, :3, :3], arm.chain.com) + kin.frames[:, :3, 3]
    return float(-(arm.chain.mass * (com_world @ arm.chain.gravity)).sum())


@settings(max_examples=25)
@given(
    st.lists(st.floats(-np.pi, np.pi), min_size=6, max_size=6),
    st.lists(st.floats(-np.pi, np.pi), min_size=6, max_size=6),
    st.floats(0.3, 3.0),
    st.sampled_from(PROFILES),
)
def test_signed_work_of_all_joints_equals_potential_energy_change(q0, q1, tf, profile) -> None:
    arm = load_robot("paper-arm")
    q0, q1 = np.array(q0), np.array(q1)
    rule = chebyshev_rule(QUADRATURE_NODES[profile])
    cuts = breakpoints(profile) * tf
    times = piece_times(cuts, rule)
    q, qd, qdd = sample_pieces(profile, q0, q1, tf, times)
    tau = arm.inverse_dynamics(q, qd, qdd)
    shape = (*times.shape, 6)
    work = joint_criteria(tau.reshape(shape), qd.reshape(shape), np.diff(cuts), rule).signed_work_j
    change = potential_energy(arm, q1) - potential_energy(arm, q0)
    scale = max(abs(change), np.abs(work).max(), 1.0)
    assert abs(work.sum() - change) <= 1e-8 * scale


def test_evaluator_work_energy_identity_on_a_task() -> None:
    arm = load_robot("paper-arm")
    task = Task(moves=(Move(start=[1.2, 0.8, 0.6], goal=[1.4, -0.6, 1.2]),))
    bases = np.array([[0.0, 0.0, 0.0], [0.4, -0.2, 0.0], [0.3, 0.1, 0.2]])
    ev = evaluate(arm, task, bases)
    assert ev.feasible.all()
    for i in range(3):
        change = potential_energy(arm, ev.q_goal[i, 0]) - potential_energy(arm, ev.q_start[i, 0])
        assert abs(ev.move_work_j[i, 0].sum() - change) < 1e-8 * max(abs(change), 1.0)


def test_energy_and_index_definitions() -> None:
    # E_t = sum of the energy joints' energies, index-ed their Euclidean norm (joint 4 not counted)
    scoring = scores.scoring((0, 1, 2), 1, "index-ed", 1.0, np.full(4, np.inf), np.full(4, np.inf))
    figures = np.empty(len(scores.FIGURES))
    joint_energy, peak = np.array([3.0, 4.0, 12.0, 7.0]), np.array([1.0, 5.0, 1.0, 1.0])
    assert scores.score(joint_energy, peak, np.zeros(4), 0, scoring, figures) == 0
    named = dict(zip(scores.FIGURES, figures, strict=True))
    assert named["energy_j"] == 19.0 and named["index_ed"] == 13.0 and named["cost"] == 13.0
    assert named["critic_torque_nm"] == 5.0 and named["pacs_t"] == 95.0
    crit = Criterion("absolute-work")
    assert crit.energy == "absolute"
