# Puma 560 bench pick-and-place: a 1.5 kg part from a feeder to a fixture on the same bench.
#
# The cell (world frame: bench top at z = 0, metres). The Puma is bolted to the bench (base plate
# at z = 0; its shoulder is 0.672 m above it). The feeder is at (0.45, 0.35), the fixture at
# (0.45, -0.35), 0.7 m apart, both in front of the robot. The Puma model's last frame is its wrist
# centre; a gripper whose fingertips are 0.15 m beyond it (the 0.056 m flange plus the fingers) is
# the tool (`tool:` below), so the task points are where the part is gripped: 0.05 m above the
# bench at the feeder, 0.07 m at the fixture. Every target is a full pose with the gripper pointing
# down (roll 180 deg); the part turns 90 deg on the way.
# The cycle (3.6 s): pick -> lift 0.15 m -> above the fixture -> place -> empty back to the feeder.
#
# Profile: quintic (smooth rest-to-rest moves, no jerk at the ends). Payload (a point mass at the
# TCP): 2 kg = the 1.5 kg part plus a ~0.5 kg gripper on the three loaded moves (rated 2.5 kg);
# 0.5 kg (the gripper alone) on the empty move back (`payload:` of that move).
#
# Criterion: energy with energy: absolute (sum of the integral of |tau qd|): the Puma's servo
# amplifiers dissipate braking energy rather than recover it.
#
# Feasibility: the model has no torque or speed ratings for the Puma (they are inf), so only reach
# and the joint ranges decide (joint 1 +-160, 2 -45..225, 3 -225..45, 4 -110..170, 5 +-100,
# 6 +-266 deg). Unlike the URs, the yaw of the base matters physically here.
#
# Human base: centred between the feeder and the fixture, 0.45 m behind them, facing them:
# (0, 0, 0), yaw 0.
#
# Search: x -0.4..0.3 m and y -0.4..0.4 m every 0.02 m (36 x 41), yaw -90..90 every 45 deg (5):
# 7,380 bases.
#
# What the search found (baseplace 2026-12-12, two runs on a 2-core machine shared with other work:
# the times are the search itself, the command's wall time with start-up and figures in brackets):
# - Human base: E = 87.02 J per cycle, feasible (front-up-flip), joint 2 peak 77.0 N m; joint 6
#   must unwind 360 deg on the return so that the cycle can repeat (its range is +-266 deg).
# - Exhaustive optimum (solve --method grid: 7,380 bases in 1.6-1.8 s [3.0-3.3 s]): (-0.08, 0.02, 0),
#   yaw -90, E = 80.41 J, 7.6% less than the human base (back-up-noflip): a little further back,
#   the arm swings less. Yaws -90, 45 and 90 deg tie (80.41 J); at yaw -45 and 0 the best is
#   83.61 J at (-0.08, 0, 0) (front-up-flip). Joint 2 peaks at 79.3 N m there.
# - solve (method auto, this file's): the whole space, as this machine evaluates its 7,380 bases
#   in well under 10 s: the exhaustive optimum above, certified exact, in 1.7-1.8 s [3.4-3.7 s].
# - PACS (default parameters): (-0.08, 0.02, 0), yaw -90, E = 80.41 J: the optimum (one of the
#   tied yaws), after 219 distinct evaluations, 0.36 s [1.9 s].
# - PACS-T, gamma = 1 (compare): (0.02, 0.06, 0), yaw -90, E = 83.17 J with 74.0 N m on joint 2.
# - Feasible: only 1,417 bases (19.2%: a diamond around the human base, see `baseplace map`).
#   Out of reach (no configuration reaches every point of the cycle): 4,110 (55.7%). A joint range
#   rules out the other 1,853 (25.1%), all in front of x = 0.04: joint 4 at 1,605 (with the gripper
#   vertical, joint 4 sits at 0 or +-180 deg and +-180 is outside its -110..170) and joint 1 (+-160)
#   at 248, all at yaw -90. Feasibility depends on the yaw at 44 of the 1,476 (x, y) cells.
# - Wall times: evaluate 1.6 s, solve (auto) 3.4-3.7 s, solve grid 3.0-3.3 s, solve pacs 1.9 s,
#   compare 8.8 s, map 5.8 s.
#
# Commands: baseplace evaluate examples/puma560_pick_place.yaml --base 0 0 0 0
#           baseplace solve | compare | map examples/puma560_pick_place.yaml [--method grid]
robot: puma560
tool: {position: [0, 0, 0.15], rpy_deg: [0, 0, 0]}   # gripper: 0.15 m beyond the wrist centre
moves:
  - start: {position: [0.45, 0.35, 0.05], rpy_deg: [180, 0, 0]}    # pick at the feeder
    goal: {position: [0.45, 0.35, 0.20], rpy_deg: [180, 0, 0]}     # lifted 0.15 m
    duration: 0.6
  - start: {position: [0.45, 0.35, 0.20], rpy_deg: [180, 0, 0]}
    goal: {position: [0.45, -0.35, 0.20], rpy_deg: [180, 0, 90]}   # above the fixture
    duration: 1.2
  - start: {position: [0.45, -0.35, 0.20], rpy_deg: [180, 0, 90]}
    goal: {position: [0.45, -0.35, 0.07], rpy_deg: [180, 0, 90]}   # placed
    duration: 0.6
  - start: {position: [0.45, -0.35, 0.07], rpy_deg: [180, 0, 90]}
    goal: {position: [0.45, 0.35, 0.05], rpy_deg: [180, 0, 0]}     # back to the feeder
    duration: 1.2
    payload: 0.5                                                    # empty: the gripper alone
profile: quintic
payload: 2.0                   # 1.5 kg part + 0.5 kg gripper, at the TCP
criterion: {name: energy, energy: absolute}
human: [0, 0, 0, 0]
search:
  x: "-0.4:0.02:0.3"
  y: "-0.4:0.02:0.4"
  z: 0
  yaw: "-90:45:90"
method: auto                   # exhaustive when this machine can afford it (about 10 s), else a certified search
