"""The seed tables of numeric IK: starts near each target on every branch, checked against the
closed form of the UR5e (an independent solver of the same chain)."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np

from baseplace import RobotModel, load_robot
from baseplace.kernels.ik_levenberg import chain_reach
from baseplace.model.ik_numeric import NumericIK
from baseplace.model.ik_seeds import PER_BRANCH, SeedTable


def numeric_ur() -> tuple[RobotModel, RobotModel]:
    """The built-in UR5e (closed form) and the same arm on numeric IK."""
    ur = load_robot("ur5e")
    ik = NumericIK.for_chain(ur.chain, ur.position_limits)  # not the closed form it would get
    return ur, RobotModel(name="numeric-ur", chain=ur.chain, position_limits=ur.position_limits, ik=ik)


def ur_table(rows: int = 4096) -> tuple[RobotModel, NumericIK, SeedTable]:
    ur, numeric = numeric_ur()
    ik = numeric.ik
    assert isinstance(ik, NumericIK)
    q = np.random.default_rng(3).uniform(-np.pi, np.pi, (rows, 6))
    codes = ik.branches.code(ur.chain, q)
    reach, _ = chain_reach(ur.chain, ur.position_limits)
    return ur, ik, SeedTable.build(q, ur.forward_kinematics(q).tool, codes, 8, reach)


def test_a_tables_starts_are_on_their_branch_nearest_first() -> None:
    ur, ik, table = ur_table()
    rows = np.arange(0, 4096, 97)
    targets = ur.forward_kinematics(table.q[rows]).tool
    starts = table.starts(targets).reshape(len(rows), 8, PER_BRANCH, 6)
    assert np.isfinite(starts).all()
    codes = ik.branches.code(ur.chain, starts)  # (T, 8, PER_BRANCH)
    assert np.all(codes == np.arange(8)[None, :, None])
    # a target that is a row's own tool pose gets that row first on its branch (distance 0)
    own = ik.branches.code(ur.chain, table.q[rows])
    np.testing.assert_array_equal(starts[np.arange(len(rows)), own, 0], table.q[rows])


def test_a_branch_the_table_lacks_gets_no_start() -> None:
    ur, ik, _ = ur_table()
    q = np.random.default_rng(4).uniform(-np.pi, np.pi, (512, 6))
    codes = ik.branches.code(ur.chain, q)
    codes[codes == 5] = 4  # branch 5 left with no rows
    table = SeedTable.build(q, ur.forward_kinematics(q).tool, codes, 8, 1.0)
    starts = table.starts(ur.forward_kinematics(q[:10]).tool, per_branch=2).reshape(10, 8, 2, 6)
    assert np.isnan(starts[:, 5]).all()
    assert np.isfinite(np.delete(starts, 5, axis=1)).all()


def test_numeric_ik_from_the_tables_finds_the_closed_forms_configurations() -> None:
    ur, numeric = numeric_ur()
    targets = ur.forward_kinematics(np.random.default_rng(12).uniform(-2.5, 2.5, (200, 6))).tool
    closed, found = ur.inverse_kinematics(targets), numeric.inverse_kinematics(targets)
    assert numeric.ik.labels == ur.ik.labels
    # every numeric solution is the closed form's on the same label, modulo turns
    both = closed.feasible & found.feasible
    gap = np.abs((closed.q[both] - found.q[both] + np.pi) % (2 * np.pi) - np.pi).max(axis=-1)
    assert gap.max() < 1e-6
    assert not (found.feasible & ~closed.feasible).any()
    # measured: 98.8% (64 random starts, the solver before the tables: 96.2%)
    share = both.sum() / closed.feasible.sum()
    assert share >= 0.975, f"{share:.3f} of the closed form's configurations found"


def test_a_pickled_solver_leaves_its_tables_behind_and_solves_alike() -> None:
    ur, numeric = numeric_ur()
    targets = ur.forward_kinematics(np.random.default_rng(13).uniform(-2.5, 2.5, (20, 6))).tool
    first = numeric.inverse_kinematics(targets)
    ik = numeric.ik
    assert isinstance(ik, NumericIK) and ik._tables
    copy = pickle.loads(pickle.dumps(ik))
    assert copy._tables == {}
    again = dataclasses.replace(numeric, ik=copy).inverse_kinematics(targets)
    np.testing.assert_array_equal(again.q, first.q)
    np.testing.assert_array_equal(again.feasible, first.feasible)


def test_a_solver_with_another_seed_builds_its_own_tables() -> None:
    ur, numeric = numeric_ur()
    targets = ur.forward_kinematics(np.random.default_rng(14).uniform(-2.5, 2.5, (5, 6))).tool
    numeric.inverse_kinematics(targets)
    ik = numeric.ik
    assert isinstance(ik, NumericIK)
    other = dataclasses.replace(ik, seed=1)
    assert other._tables == {} and ik._tables
    dataclasses.replace(numeric, ik=other).inverse_kinematics(targets)
    key = next(iter(ik._tables))
    assert not np.array_equal(other._tables[key].q, ik._tables[key].q)
