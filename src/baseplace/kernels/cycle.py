"""A whole cycle at many bases, fused: joint paths -> inverse dynamics -> work and peaks -> the
cycle's sums -> costs, rated limits and the configuration each base keeps, in one compiled call
per chunk of bases.

Per (base, configuration) the kernel takes the joint positions at every move's start and goal
(from the IK, which runs before it), and for each move in turn samples its rest-to-rest path at
the quadrature nodes, runs the recursive Newton–Euler pass with the move's payload and integrates
the result; the moves' figures are summed over the cycle as they come. Everything lives in the
element's own samples and workspace (a few thousand floats at most): no array of the chunk's
trajectories, torques or per-piece figures is made, and no numpy step runs between the moves.
Then every configuration is scored and each base's configuration chosen (:mod:`~.scores`). The
pieces are the compiled functions the other kernels use
(:func:`~baseplace.kernels.trajectories.along_path_of_element`,
:func:`~baseplace.kernels.dynamics.rnea_block`,
:func:`~baseplace.kernels.quadrature.element_criteria`, the rules of :mod:`~.choice`), so each
formula keeps one home; the definitions of the figures are in docs/conventions.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from .chain import Chain, FloatArray
from .compiled import serial_and_parallel, spread, thread_count
from .dynamics import PARALLEL_SAMPLES, add_armature, rnea_arrays, rnea_block, rnea_workspace
from .quadrature import ELEMENT_BLOCK, RuleArrays, criteria_workspace, element_criteria
from .scores import FIGURES, Scoring, larger, score_all
from .trajectories import along_path_of_element

#: How many times :data:`~.dynamics.PARALLEL_SAMPLES` a whole cycle's samples must be for a batch
#: too small per move to take every thread anyway (25 bases of the paper's arm on a cycle of 2,000
#: moves, or one base on a cycle of some 8,000).
LONG_CYCLE = 256


@numba.njit(cache=True, nogil=True)
def _all_finite(ends: FloatArray) -> bool:
    """Whether every joint position of an element's cycle (2M, n) is finite."""
    for p in range(ends.shape[0]):
        for j in range(ends.shape[1]):
            if not math.isfinite(ends[p, j]):
                return False
    return True


@numba.njit(cache=True, nogil=True)
def _peak_rates(ends: FloatArray, duration_s: FloatArray, rate_factor: float, out: FloatArray) -> None:
    """Per joint the largest rate over the cycle's moves, ``rate_factor |q1 - q0| / T``, into
    ``out`` (n,) from the ends (2M, n); NaN where an end is NaN."""
    for m in range(duration_s.shape[0]):
        for j in range(ends.shape[1]):
            rate = abs(ends[2 * m + 1, j] - ends[2 * m, j]) * rate_factor / duration_s[m]
            out[j] = rate if m == 0 else larger(out[j], rate)


def _cycle(
    ends: FloatArray,
    source: NDArray[np.int64],
    duration_s: FloatArray,
    path_of_move: NDArray[np.int64],
    chain_of_move: NDArray[np.int64],
    s: FloatArray,
    ds: FloatArray,
    dds: FloatArray,
    half_piece_s: FloatArray,
    rate_factor: float,
    absolute_energy: bool,
    offset: FloatArray,
    place_r: FloatArray,
    place_p: FloatArray,
    prismatic: NDArray[np.bool_],
    mass: FloatArray,
    com: FloatArray,
    inertia: FloatArray,
    loaded: NDArray[np.int64],
    accel0: FloatArray,
    armature: FloatArray,
    rule: RuleArrays,
    block_size: int,
    scoring: Scoring,
    choose: bool,
    keep_moves: bool,
    reason: NDArray[np.int64],
    move_work: FloatArray,
    joint_energy: FloatArray,
    absolute: FloatArray,
    peak: FloatArray,
    peak_rate: FloatArray,
    figures: FloatArray,
    choice: NDArray[np.intp],
    any_feasible: NDArray[np.bool_],
) -> None:
    """The cycle's figures of every (base b, configuration c) of joint ends (N, k, 2M, n) (see
    :func:`cycle_criteria`); the dynamics of b are ``source[b]``'s when that is another base."""
    n_bases, k, _, n = ends.shape
    n_moves = duration_s.shape[0]
    n_pieces = half_piece_s.shape[1]
    samples = s.shape[1]
    n_nodes = samples // n_pieces
    n_elements = n_bases * k
    n_blocks = (n_elements + block_size - 1) // block_size
    for block in numba.prange(n_blocks):
        # one element's samples and workspace, reused by the block's elements and moves
        q = np.empty((samples, n))
        qd = np.empty((samples, n))
        qdd = np.empty((samples, n))
        tau = np.empty((samples, n))
        piece_signed = np.empty((n_pieces, n))
        piece_absolute = np.empty((n_pieces, n))
        piece_peak = np.empty((n_pieces, n))
        work = np.empty(n)
        dynamics = rnea_workspace(mass.shape[1])
        criteria = criteria_workspace(rule)
        # a block's elements are spread over the batch: the threads take the blocks in contiguous
        # runs, and a batch's work is not (configurations out of reach are skipped at once)
        for element in range(block, n_elements, n_blocks):
            b, c = element // k, element % k
            _peak_rates(ends[b, c], duration_s, rate_factor, peak_rate[b, c])
            if source[b] != b:
                continue  # shared, copied below
            if not _all_finite(ends[b, c]):
                # no IK solution at some point of the cycle: no dynamics at any move
                if keep_moves:
                    move_work[b, :, c] = np.nan
                joint_energy[b, c] = np.nan
                absolute[b, c] = np.nan
                peak[b, c] = np.nan
                continue
            for m in range(n_moves):
                path, chain = path_of_move[m], chain_of_move[m]
                along_path_of_element(
                    ends[b, c, 2 * m], ends[b, c, 2 * m + 1], s[path], ds[path], dds[path], q, qd, qdd
                )
                bodies = loaded[chain]
                tau[:] = 0.0  # the joints past the last loaded body are not computed
                rnea_block(
                    q,
                    qd,
                    qdd,
                    0,
                    samples,
                    offset[:bodies],
                    place_r[:bodies],
                    place_p[:bodies],
                    prismatic[:bodies],
                    mass[chain, :bodies],
                    com[chain, :bodies],
                    inertia[chain, :bodies],
                    accel0,
                    tau,
                    dynamics,
                )
                add_armature(tau, qdd, armature)
                element_criteria(
                    tau.reshape(n_pieces, n_nodes, n),
                    qd.reshape(n_pieces, n_nodes, n),
                    rule,
                    piece_signed,
                    piece_absolute,
                    piece_peak,
                    criteria,
                )
                _add_move(
                    m,
                    piece_signed,
                    piece_absolute,
                    piece_peak,
                    half_piece_s[path],
                    work,
                    joint_energy[b, c],
                    absolute[b, c],
                    peak[b, c],
                )
                if keep_moves:
                    move_work[b, m, c] = work
            if absolute_energy:
                joint_energy[b, c] = absolute[b, c]
    for b in range(n_bases):
        if source[b] != b:
            if keep_moves:
                move_work[b] = move_work[source[b]]
            joint_energy[b] = joint_energy[source[b]]
            absolute[b] = absolute[source[b]]
            peak[b] = peak[source[b]]
    score_all(joint_energy, peak, peak_rate, scoring, choose, reason, figures, choice, any_feasible)


@numba.njit(cache=True, nogil=True)
def _add_move(
    m: int,
    piece_signed: FloatArray,
    piece_absolute: FloatArray,
    piece_peak: FloatArray,
    half_piece_s: FloatArray,
    move_work: FloatArray,
    cycle_signed_energy: FloatArray,
    cycle_absolute: FloatArray,
    cycle_peak: FloatArray,
) -> None:
    """Move m's signed work per joint into ``move_work`` (n,), its magnitude and the move's absolute
    work added to the cycle's, and its peak torque folded into the cycle's (n,), from its pieces'
    figures (P, n) over [-1, 1] (a piece's time is ``half_piece_s`` (P,) times its [-1, 1]
    coordinate); the cycle's sums start at move 0."""
    for j in range(piece_signed.shape[1]):
        signed = piece_signed[0, j] * half_piece_s[0]
        work = piece_absolute[0, j] * half_piece_s[0]
        top = piece_peak[0, j]
        for p in range(1, piece_signed.shape[0]):
            signed += piece_signed[p, j] * half_piece_s[p]
            work += piece_absolute[p, j] * half_piece_s[p]
            top = larger(top, piece_peak[p, j])
        move_work[j] = signed
        if m == 0:
            cycle_signed_energy[j], cycle_absolute[j], cycle_peak[j] = abs(signed), work, top
        else:
            cycle_signed_energy[j] += abs(signed)
            cycle_absolute[j] += work
            cycle_peak[j] = larger(cycle_peak[j], top)


_cycle_serial, _cycle_parallel = serial_and_parallel(_cycle, cache=True, nogil=True, error_model="numpy")


@dataclass(frozen=True, eq=False)
class CycleArrays:
    """What every call for one task shares: each move's duration, path samples and payload, as
    the kernel takes them (made once by :func:`cycle_arrays`)."""

    duration_s: FloatArray
    path_of_move: NDArray[np.int64]
    chain_of_move: NDArray[np.int64]
    s: FloatArray
    rate: FloatArray
    acceleration: FloatArray
    half_piece_s: FloatArray
    rate_factor: float
    chains: tuple[Any, ...]


def cycle_arrays(
    duration_s: Sequence[float] | FloatArray,
    paths: Sequence[tuple[FloatArray, FloatArray, FloatArray, FloatArray]],
    path_of_move: Sequence[int],
    chains: Sequence[Chain],
    chain_of_move: Sequence[int],
    rate_factor: float,
) -> CycleArrays:
    """:class:`CycleArrays` of a cycle.

    Parameters
    ----------
    duration_s : sequence of float, length M
        Each move's duration [s].
    paths : sequence of (s, rate, acceleration, piece_durations_s)
        Each distinct path: the normalised profile and its time derivatives [1/s, 1/s^2] at the
        quadrature nodes (T,) of every piece, and the pieces' durations (P,) [s].
    path_of_move : sequence of int, length M
        Which path each move follows.
    chains : sequence of Chain
        The robot with each distinct payload (the same kinematics).
    chain_of_move : sequence of int, length M
        Which chain each move carries.
    rate_factor : float
        The profile's peak normalised rate (:func:`~.trajectories.peak_rate_factor`).
    """
    rnea = [rnea_arrays(chain) for chain in chains]
    most = max(len(r[4]) for r in rnea)
    loaded = np.array([len(r[4]) for r in rnea], dtype=np.int64)
    longest = max(rnea, key=lambda r: len(r[4]))

    def stacked(i: int, shape: tuple[int, ...]) -> FloatArray:
        out = np.zeros((len(rnea), most, *shape))
        for c, r in enumerate(rnea):
            out[c, : len(r[i])] = r[i]
        return out

    shared = tuple(np.ascontiguousarray(a) for a in longest[:4])  # joint offsets and placements
    kernel_chains = (
        *shared,
        stacked(4, ()),
        stacked(5, (3,)),
        stacked(6, (9,)),
        loaded,
        np.ascontiguousarray(longest[7]),
        np.ascontiguousarray(longest[8]),
    )
    return CycleArrays(
        duration_s=np.ascontiguousarray(duration_s, dtype=float),
        path_of_move=np.asarray(path_of_move, dtype=np.int64),
        chain_of_move=np.asarray(chain_of_move, dtype=np.int64),
        s=np.ascontiguousarray(np.stack([p[0] for p in paths]), dtype=float),
        rate=np.ascontiguousarray(np.stack([p[1] for p in paths]), dtype=float),
        acceleration=np.ascontiguousarray(np.stack([p[2] for p in paths]), dtype=float),
        half_piece_s=np.ascontiguousarray(0.5 * np.stack([p[3] for p in paths]), dtype=float),
        rate_factor=float(rate_factor),
        chains=kernel_chains,
    )


@dataclass(frozen=True, eq=False)
class CycleCriteria:
    """The cycle's figures per (base, configuration), NaN where a configuration has no IK
    solution at some point (no dynamics computed); ``peak_rate`` is computed from the ends alone.

    Attributes
    ----------
    move_work_j : ndarray, shape (N, M, k, n)
        Signed work of every joint in every move [J] (no bases, shape (0, M, k, n), unless kept).
    joint_energy_j : ndarray, shape (N, k, n)
        Per-joint energy of the cycle: the sum of the moves' |signed work|, or their absolute
        work (``absolute_energy``) [J].
    absolute_work_j : ndarray, shape (N, k, n)
        Per-joint absolute work of the cycle [J].
    peak_torque_nm : ndarray, shape (N, k, n)
        Per-joint peak |torque| over the cycle [N m].
    peak_rate : ndarray, shape (N, k, n)
        Per-joint peak rate over the cycle's moves [rad/s or m/s].
    figures : ndarray, shape (N, k, 8)
        Per configuration the figures named by :data:`FIGURES` (:meth:`figure` reads one).
    choice, any_feasible : ndarray, shape (N,)
        The configuration each base keeps and whether any is feasible (when chosen).
    """

    move_work_j: FloatArray
    joint_energy_j: FloatArray
    absolute_work_j: FloatArray
    peak_torque_nm: FloatArray
    peak_rate: FloatArray
    figures: FloatArray
    choice: NDArray[np.intp]
    any_feasible: NDArray[np.bool_]

    def figure(self, name: str) -> FloatArray:
        """One of :data:`FIGURES` per (base, configuration), (N, k)."""
        return self.figures[..., FIGURES.index(name)]


def cycle_criteria(
    ends: FloatArray,
    cycle: CycleArrays,
    rule: RuleArrays,
    absolute_energy: bool,
    source: NDArray[np.int64],
    scores: Scoring,
    reason: NDArray[np.int64],
    choose: bool = True,
    keep_moves: bool = True,
) -> CycleCriteria:
    """The cycle's figures at many bases, scored, and the configuration each base keeps: one
    compiled call.

    Parameters
    ----------
    ends : ndarray, shape (N, k, 2M, n)
        Joint positions at every move's start and goal (move m from point 2m to 2m + 1), per base
        and configuration; NaN where there is no IK solution.
    cycle : CycleArrays
    rule : RuleArrays
        The quadrature rule's arrays (:attr:`~.quadrature.ChebyshevRule.arrays`).
    absolute_energy : bool
        Whether a joint's energy is its absolute work rather than the sum of |signed work|.
    source : ndarray of int, shape (N,)
        The base whose dynamics each base shares (itself, or an earlier one that differs by its
        yaw alone: :func:`~.symmetry.yaw_sources`).
    scores : Scoring
        How a configuration is scored (:func:`scoring`).
    reason : ndarray of int64, shape (N, k)
        Each configuration's reason after reach and position ranges; changed in place to the
        reason after the rated limits and the criteria's finiteness
        (:func:`~.choice.rated_limit_reason`).
    choose : bool
        Whether to choose each base's configuration (:func:`~.choice.choose_configuration`) now:
        not when a later check (the cell's) may still rule some out.
    keep_moves : bool
        Whether to keep every move's signed work (``move_work_j``); without it (a search's cost
        alone) nothing the size of the cycle is held, whatever its number of moves.

    Returns
    -------
    CycleCriteria
    """
    ends = np.ascontiguousarray(ends, dtype=float)
    n_bases, k, n_points, n = ends.shape
    n_moves = n_points // 2
    source = np.ascontiguousarray(source, dtype=np.int64)
    # the kernel copies a shared base's dynamics from its source after computing the sources'
    earlier = (source >= 0) & (source <= np.arange(n_bases))
    if source.shape != (n_bases,) or not earlier.all() or np.any(source[source] != source):
        raise ValueError("source: each base's must be itself or an earlier base that is its own source")
    move_work = np.empty((n_bases if keep_moves else 0, n_moves, k, n))
    joint_energy, absolute, peak, peak_rate = (np.empty((n_bases, k, n)) for _ in range(4))
    figures = np.empty((n_bases, k, len(FIGURES)))
    choice = np.zeros(n_bases, dtype=np.intp)
    any_feasible = np.zeros(n_bases, dtype=np.bool_)
    # threads when one move of the batch has as many samples as the RNEA kernel takes threads
    # for, or the whole cycle many times that: woken for a search's step of a few bases, they
    # would save less than they cost (GNU OpenMP's threads spin for about a millisecond after)
    elements = n_bases * k
    per_move = elements * cycle.s.shape[1]
    parallel = spread(max(per_move, per_move * n_moves // LONG_CYCLE), PARALLEL_SAMPLES)
    kernel: Callable[..., None] = _cycle_parallel if parallel else _cycle_serial
    # (base, configuration) elements share a workspace in blocks; smaller blocks on many threads,
    # so that every thread has some
    block_size = max(1, min(ELEMENT_BLOCK, elements // (16 * thread_count()))) if parallel else ELEMENT_BLOCK
    kernel(
        ends,
        source,
        cycle.duration_s,
        cycle.path_of_move,
        cycle.chain_of_move,
        cycle.s,
        cycle.rate,
        cycle.acceleration,
        cycle.half_piece_s,
        cycle.rate_factor,
        absolute_energy,
        *cycle.chains,
        rule,
        block_size,
        scores,
        choose,
        keep_moves,
        reason,
        move_work,
        joint_energy,
        absolute,
        peak,
        peak_rate,
        figures,
        choice,
        any_feasible,
    )
    return CycleCriteria(move_work, joint_energy, absolute, peak, peak_rate, figures, choice, any_feasible)
