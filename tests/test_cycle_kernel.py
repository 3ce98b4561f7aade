"""The fused cycle kernel (every move's path -> RNEA -> criteria, the cycle's sums, the scores and
the configuration choice, per base) against the separate pieces composed, each of which is
checked against its own reference (Pinocchio for the RNEA, dense quadrature for the criteria),
and its scores, reasons and choice against the rules written out in numpy."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import choice_by_numpy, reasons_by_numpy
from hypothesis import given, settings
from hypothesis import strategies as st

import baseplace as bp
from baseplace.kernels import compiled, cycle, scores
from baseplace.kernels.costs import COST_FIGURE, pacs_t_cost
from baseplace.kernels.criteria import joint_criteria, piece_times
from baseplace.kernels.quadrature import ChebyshevRule, chebyshev_rule
from baseplace.kernels.reasons import Reason
from baseplace.kernels.trajectories import (
    QUADRATURE_NODES,
    breakpoints,
    path_samples,
    peak_rate_factor,
    sample_pieces,
)

DURATIONS_S = (0.8, 1.3, 0.8)  # two moves share a path, one does not
PAYLOADS_KG = (2.5, 0.0, 2.5)  # and two share a payload (the empty arm loads fewer bodies)


def _cycle_of(robot: bp.RobotModel, profile: str) -> tuple[cycle.CycleArrays, ChebyshevRule]:
    rule = chebyshev_rule(QUADRATURE_NODES[profile])
    durations = sorted(set(DURATIONS_S))
    paths = []
    for duration_s in durations:
        cuts = breakpoints(profile) * duration_s
        samples = path_samples(profile, duration_s, piece_times(cuts, rule))
        paths.append((samples.s, samples.rate, samples.acceleration, np.diff(cuts)))
    payloads = sorted(set(PAYLOADS_KG))
    arrays = cycle.cycle_arrays(
        DURATIONS_S,
        paths,
        [durations.index(d) for d in DURATIONS_S],
        [robot.with_payload(p).chain for p in payloads],
        [payloads.index(p) for p in PAYLOADS_KG],
        peak_rate_factor(profile),
    )
    return arrays, rule


def _scoring(robot: bp.RobotModel, kind: str = "index-ed", gamma: float = 1.0) -> scores.Scoring:
    return scores.scoring((0, 1, 2), 1, kind, gamma, robot.velocity_limits, robot.torque_limits)


def _run(
    robot: bp.RobotModel,
    profile: str,
    ends: np.ndarray,
    source: np.ndarray | None = None,
    absolute_energy: bool = False,
) -> cycle.CycleCriteria:
    arrays, rule = _cycle_of(robot, profile)
    n_bases, k = ends.shape[:2]
    source = np.arange(n_bases) if source is None else source
    reason = np.zeros((n_bases, k), dtype=np.int64)
    scoring = _scoring(robot)
    return cycle.cycle_criteria(ends, arrays, rule.arrays, absolute_energy, source, scoring, reason)


def _random_ends(robot: bp.RobotModel, n_bases: int, k: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-2, 2, size=(n_bases, k, 2 * len(DURATIONS_S), robot.n_joints))


def _composed(robot: bp.RobotModel, profile: str, ends: np.ndarray) -> dict[str, np.ndarray]:
    """The figures from the separate kernels: sampled paths, the RNEA, the quadrature."""
    rule = chebyshev_rule(QUADRATURE_NODES[profile])
    n_bases, k, _, n = ends.shape
    signed, absolute, peak, rates = [], [], [], []
    for m, (duration_s, payload_kg) in enumerate(zip(DURATIONS_S, PAYLOADS_KG, strict=True)):
        start, goal = ends[:, :, 2 * m].reshape(-1, n), ends[:, :, 2 * m + 1].reshape(-1, n)
        cuts = breakpoints(profile) * duration_s
        times = piece_times(cuts, rule)
        q, qd, qdd = sample_pieces(profile, start, goal, duration_s, times)
        tau = robot.with_payload(payload_kg).inverse_dynamics(q, qd, qdd)
        shape = (len(start), *times.shape, n)
        crit = joint_criteria(tau.reshape(shape), qd.reshape(shape), np.diff(cuts), rule)
        signed.append(crit.signed_work_j.reshape(n_bases, k, n))
        absolute.append(crit.absolute_work_j.reshape(n_bases, k, n))
        peak.append(crit.peak_torque_nm.reshape(n_bases, k, n))
        rates.append(np.abs(goal - start).reshape(n_bases, k, n) * peak_rate_factor(profile) / duration_s)
    return {
        "move_work_j": np.stack(signed, axis=1),
        "signed_energy": np.abs(np.stack(signed)).sum(axis=0),
        "absolute_work_j": np.sum(absolute, axis=0),
        "peak_torque_nm": np.max(peak, axis=0),
        "peak_rate": np.max(rates, axis=0),
    }


@pytest.mark.parametrize("name", ["paper-arm", "puma560", "ur5e"])
@pytest.mark.parametrize("profile", ["cubic", "quintic", "trapezoidal"])
def test_the_cycle_kernel_equals_the_kernels_composed(
    monkeypatch: pytest.MonkeyPatch, name: str, profile: str
) -> None:
    robot = bp.load_robot(name)  # the Puma carries motor armature
    ends = _random_ends(robot, 80, 2, seed=7)  # 160 elements: the parallel kernel
    expected = _composed(robot, profile, ends)
    ran: list[str] = []
    for copy in ("_cycle_serial", "_cycle_parallel"):
        kernel = getattr(cycle, copy)
        monkeypatch.setattr(cycle, copy, lambda *a, _k=kernel, _c=copy: (ran.append(_c), _k(*a))[1])
    for rows, copy in ((slice(None), "_cycle_parallel"), (slice(0, 2), "_cycle_serial")):
        for absolute_energy in (False, True):
            ran.clear()
            got = _run(robot, profile, ends[rows], absolute_energy=absolute_energy)
            assert ran == [copy]
            for field in ("move_work_j", "absolute_work_j", "peak_torque_nm", "peak_rate"):
                np.testing.assert_allclose(
                    getattr(got, field), expected[field][rows], rtol=1e-12, atol=1e-10, err_msg=field
                )
            energy = expected["absolute_work_j" if absolute_energy else "signed_energy"][rows]
            np.testing.assert_allclose(got.joint_energy_j, energy, rtol=1e-12, atol=1e-10)


def test_serial_and_parallel_cycle_kernels_give_the_same_bits(monkeypatch: pytest.MonkeyPatch) -> None:
    robot = bp.load_robot("ur5e")
    ends = _random_ends(robot, 60, 8, seed=5)
    monkeypatch.setattr(compiled, "spread", lambda work, threshold: False)
    monkeypatch.setattr(cycle, "spread", lambda work, threshold: False)
    serial = _run(robot, "cubic", ends)
    monkeypatch.setattr(cycle, "spread", lambda work, threshold: True)
    parallel = _run(robot, "cubic", ends)
    for field in (
        "move_work_j",
        "joint_energy_j",
        "absolute_work_j",
        "peak_torque_nm",
        "peak_rate",
        "figures",
    ):
        np.testing.assert_array_equal(getattr(serial, field), getattr(parallel, field), err_msg=field)
    np.testing.assert_array_equal(serial.choice, parallel.choice)


def test_a_configuration_with_a_nan_point_gets_no_dynamics_and_leaves_the_others_alone() -> None:
    # the evaluator marks a configuration with no IK solution at some point by NaN there, and
    # relies on the kernel to skip every move of it, not only the moves that touch the point
    robot = bp.load_robot("ur5e")
    ends = _random_ends(robot, 40, 2, seed=3)
    missing = np.zeros(ends.shape[:2], dtype=bool)
    missing[[0, 7, 39], [0, 1, 1]] = True
    ends[0, 0, 1, 2] = np.nan  # move 0's goal
    ends[7, 1, 4, 0] = np.nan  # move 2's start
    ends[39, 1, 5, :] = np.nan  # the last goal, every joint
    got = _run(robot, "cubic", ends)
    expected = _composed(robot, "cubic", np.where(missing[..., None, None], 0.0, ends))
    for field, reference in (
        ("joint_energy_j", "signed_energy"),
        ("absolute_work_j", "absolute_work_j"),
        ("peak_torque_nm", "peak_torque_nm"),
    ):
        values = getattr(got, field)
        assert np.isnan(values[missing]).all(), field
        np.testing.assert_allclose(values[~missing], expected[reference][~missing], rtol=1e-12, atol=1e-10)
    assert np.isnan(np.moveaxis(got.move_work_j, 1, 2)[missing]).all()
    # the rates come from each configuration's own ends
    assert np.isnan(got.peak_rate[0, 0, 2]) and np.isfinite(got.peak_rate[0, 0, :2]).all()
    assert (got.figure("masked_cost")[missing] == np.inf).all()


def test_a_base_sharing_another_ones_dynamics_gets_them_and_keeps_its_own_rates() -> None:
    robot = bp.load_robot("paper-arm")
    ends = _random_ends(robot, 6, 2, seed=11)
    ends[4] = ends[1]
    ends[4, :, :, 0] += 0.3  # joint 1 turned (a yaw): the same dynamics, by the symmetry
    ends[4, :, 1, 0] += 0.2  # but its first move is longer for joint 1: not the same rates
    source = np.array([0, 1, 2, 3, 1, 5])
    got = _run(robot, "cubic", ends, source)
    alone = _run(robot, "cubic", ends)
    for field in ("move_work_j", "joint_energy_j", "absolute_work_j", "peak_torque_nm"):
        np.testing.assert_array_equal(getattr(got, field)[4], getattr(got, field)[1], err_msg=field)
        others, others_alone = np.delete(getattr(got, field), 4, 0), np.delete(getattr(alone, field), 4, 0)
        np.testing.assert_array_equal(others, others_alone)
    np.testing.assert_array_equal(got.peak_rate, alone.peak_rate)
    assert not np.array_equal(got.peak_rate[4], got.peak_rate[1])


def _numpy_scores(
    joint_energy: np.ndarray,
    peak: np.ndarray,
    peak_rate: np.ndarray,
    reason: np.ndarray,
    kind: str,
    gamma: float,
    limits: tuple[np.ndarray, np.ndarray],
) -> dict[str, np.ndarray]:
    """The scores as the numpy rules give them: costs.py, Criterion.cost, the choice's kernels."""
    criterion = bp.Criterion(kind, gamma=gamma, energy="absolute" if kind == "absolute-work" else None)
    chosen = joint_energy[..., [0, 1, 2]]
    energy, index_ed = chosen.sum(axis=-1), np.sqrt((chosen**2).sum(axis=-1))
    critic = peak[..., 1]
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        pacs_t = pacs_t_cost(energy, critic, gamma)
        cost = criterion.cost(index_ed, energy, critic)
        speed, torque = (peak_rate / limits[0]).max(-1), (peak / limits[1]).max(-1)
    reason, masked = reasons_by_numpy(reason, speed, torque, cost, index_ed, pacs_t)
    choice, any_ok = choice_by_numpy(masked, reason, speed, torque)
    return {
        "index_ed": index_ed,
        "energy_j": energy,
        "critic_torque_nm": critic,
        "pacs_t": pacs_t,
        "cost": cost,
        "speed_excess": speed,
        "torque_excess": torque,
        "masked_cost": masked,
        "reason": reason,
        "choice": choice,
        "any_ok": any_ok,
    }


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(sorted(COST_FIGURE)),
    gamma=st.sampled_from([-1.0, 0.0, 0.5, 1.0, 2.0, 1.7, -2.3]),
)
def test_the_kernel_scores_as_the_numpy_rules_do(seed: int, kind: str, gamma: float) -> None:
    # figures near the limits, some NaN or infinite, some reasons already set: the same bits
    rng = np.random.default_rng(seed)
    n_bases, k, n = 12, 4, 6
    joint_energy = rng.exponential(3.0, (n_bases, k, n))
    peak = rng.exponential(50.0, (n_bases, k, n))
    peak_rate = rng.exponential(1.0, (n_bases, k, n))
    for a in (joint_energy, peak, peak_rate):
        a[rng.random(a.shape) < 0.03] = np.nan
    peak[rng.random(peak.shape) < 0.02] = np.inf
    joint_energy[rng.random(joint_energy.shape) < 0.05] = 0.0
    peak[rng.random(peak.shape) < 0.05] = 0.0  # a massless critic joint: 0 ** -1
    peak_rate[rng.random(peak_rate.shape) < 0.05] = 0.0
    reason = np.where(rng.random((n_bases, k)) < 0.3, rng.integers(1, 4, (n_bases, k)), 0).astype(np.int64)
    velocity_limits = rng.uniform(1.0, 4.0, n)
    velocity_limits[rng.random(n) < 0.1] = np.inf  # no rated speed
    torque_limits = rng.uniform(50.0, 300.0, n)
    expected = _numpy_scores(
        joint_energy, peak, peak_rate, reason, kind, gamma, (velocity_limits, torque_limits)
    )
    scoring = scores.scoring((0, 1, 2), 1, kind, gamma, velocity_limits, torque_limits)
    figures = np.empty((n_bases, k, len(scores.FIGURES)))
    got_reason = reason.copy()
    choice = np.empty(n_bases, dtype=np.intp)
    any_ok = np.empty(n_bases, dtype=np.bool_)
    scores.score_all(joint_energy, peak, peak_rate, scoring, True, got_reason, figures, choice, any_ok)
    for i, name in enumerate(scores.FIGURES):
        if gamma in (-1.0, 0.0, 0.5, 1.0, 2.0) or name not in ("pacs_t", "cost", "masked_cost"):
            np.testing.assert_array_equal(figures[..., i], expected[name], err_msg=name)
        else:  # libm's pow here, numpy's own (vectorised on some CPUs) there: the last bit may differ
            np.testing.assert_allclose(figures[..., i], expected[name], rtol=4e-16, atol=0, err_msg=name)
    np.testing.assert_array_equal(got_reason, expected["reason"])
    np.testing.assert_array_equal(choice, expected["choice"])
    np.testing.assert_array_equal(any_ok, expected["any_ok"])
    assert (got_reason != Reason.FEASIBLE).any()  # the rules did something to check


def test_a_cost_only_call_keeps_no_move_and_scores_the_same() -> None:
    robot = bp.load_robot("puma560")
    ends = _random_ends(robot, 30, 8, seed=2)
    ends[3, 2, 0] = np.nan
    arrays, rule = _cycle_of(robot, "quintic")
    runs = []
    for keep_moves in (True, False):
        reason = np.zeros(ends.shape[:2], dtype=np.int64)
        source = np.arange(len(ends))
        runs.append(
            cycle.cycle_criteria(
                ends, arrays, rule.arrays, False, source, _scoring(robot, "energy"), reason, True, keep_moves
            )
        )
    kept, costs_only = runs
    assert kept.move_work_j.shape == (30, 3, 8, robot.n_joints)
    assert costs_only.move_work_j.shape == (0, 3, 8, robot.n_joints)
    for field in ("joint_energy_j", "absolute_work_j", "peak_torque_nm", "peak_rate", "figures", "choice"):
        np.testing.assert_array_equal(getattr(kept, field), getattr(costs_only, field), err_msg=field)
