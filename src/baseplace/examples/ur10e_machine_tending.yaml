# UR10e machine tending: loading 8 kg blanks from a table into the vise of a machining centre.
#
# The cell (world frame: floor at z = 0, metres). The machine's door opening is the plane y = 0.8;
# its vise is 0.35 m inside, at (0, 1.15), the gripped blank's grip point 0.82 m above the floor
# when it is seated. The blanks wait on a table to the robot's right (from x = 0.6), at (0.85, 0)
# with the grip point at 0.75 m. The UR10e stands on a 0.5 m stand (base plate at z = 0.5). A
# two-finger gripper is mounted on the flange: the task points are its TOOL CENTRE POINT (between
# the fingertips, 0.2 m along the flange axis: `tool:` below), each a full pose with the tool
# pointing down (roll 180 deg); the blank is turned 90 deg about the vertical on its way.
# The cycle (5.6 s): pick on the table -> lift 0.2 m -> in front of the door, outside the machine
# -> reach in and down into the vise -> back out to the door (empty) -> back to the table (empty).
#
# Profile: trapezoidal (a UR's movej). Payload (a point mass at the TCP): 10 kg = the 8 kg blank
# plus the 2 kg gripper on the three loaded moves; 2 kg (the gripper alone) on the two empty moves
# (`payload:` of those moves).
#
# Criterion: energy with energy: absolute (sum of the integral of |tau qd| over the joints): the
# drives do not feed braking energy back, so that is what the cell draws. A designer who wants
# torque margin on the shoulder for a heavier blank later would use pacs-t instead (`compare`).
#
# Human base: centred on the door, 0.6 m in front of it, facing +x: (0, 0.2, 0.5), yaw 0.
#
# Search: x -0.6..0.44 m every 0.04 m (27; the table starts at x = 0.6), y -0.16..0.56 m every
# 0.04 m (19; the stand must stay outside the machine), z fixed by the stand, yaw every 90 deg (4):
# 2,052 bases. The built-in UR10e takes its masses, inertias and limits from UR's ROS 2
# description: every joint has a +-360 deg range except the elbow (+-180 deg), and the +-360 deg
# joints move the short way. A base yaw only adds to shoulder_pan, whose +-360 deg range absorbs
# any yaw, so the yaw changes nothing physical: the four yaws give the same feasibility (the same
# reason and limiting joint at every infeasible base) and the same energy (to 5e-15 relative) at
# every (x, y) (checked over the whole grid, each yaw evaluated on its own); the yaw axis is kept
# as that check.
#
# The cell (`cell:` below): the floor; the blanks' table (top at 0.70 m, from x = 0.6); the
# machine's front wall at y = 0.8..0.85 with its door (x -0.4..0.4, z 0.6..1.5 m), its bed and the
# vise inside; an operator aisle (x < -0.5) the stand may not stand in; the stand's 0.4 m plate.
# Links stay 1 cm clear of all of it. The gripper is not part of the arm's geometry (it ends at
# the flange), so the fingers' own clearance is the designer's to check.
#
# What the search found (baseplace 2026-12-16, two runs on a 2-core machine shared with other work:
# the times are the search itself, the command's wall time with start-up in brackets, both
# without --out):
# - Human base: E = 514.99 J per cycle, feasible (back-up-flip). The cheaper elbow-down
#   configuration (back-down-flip, 365.20 J) is infeasible there: "forearm_link hits table in
#   move 1 at t = 0.00 s", the elbow dips into the table at the pick. Nearest approach with the
#   elbow up: 7.1 cm, wrist_1_link to machine_wall_right on the way out of the machine.
# - Exhaustive optimum (solve --method grid: 2,052 bases in 1.1-1.2 s [2.4-2.9 s]): (-0.16, 0,
#   0.5) (every yaw ties; the grid reports -180), E = 301.28 J: 41.5% less than the human base.
#   Configuration back-down-flip: from there the lowered elbow stays in front of the table, 1.9 cm
#   clear of it at the pick (the nearest approach of the cycle). Peaks: shoulder_lift 88% of its
#   torque, wrist_1 104 deg/s (58%).
# - Without the cell (cell: removed) the optimum was (0.32, 0.04, 0.5), 249.58 J, with the elbow
#   under the table top: "upper_arm_link hits table in move 1 at t = 0.00 s" now, and the best
#   configuration left there costs 551.74 J.
# - solve (method auto, this file's): the whole space, as this machine evaluates its 2,052 bases
#   in well under 10 s: the exhaustive optimum above, certified exact, in 0.9 s [2.6 s].
# - PACS (default parameters): (0.20, 0.20, 0.5), yaw 90, E = 399.65 J (22.4% less than the human
#   base, but 32.6% above the optimum: it stays elbow-up) after 170 distinct evaluations,
#   0.71-0.74 s [2.4-2.7 s].
# - Feasible: 632 bases (30.8%). The stand stands in the operator aisle at 608 (x <= -0.32) and in
#   the table at 136. Out of reach: 320. Rated SPEED binds at 292: shoulder_pan (120 deg/s) at 260
#   (x 0.16..0.44, y >= 0.12, beside the table; up to 34% over) and the elbow at 32 (x -0.16..0.04,
#   y >= 0.44, close to the door; up to 138% over: its +-180 deg range makes it turn the long way
#   round on the reach into the vise). Collision at 64: "forearm_link hits machine_wall_right"
#   (x 0.08..0.16, y 0.24..0.52, reaching into the machine at a slant). No joint range binds.
#   Rated TORQUE does not bind with 10 kg: at most 96% on shoulder_lift.
#
# Commands: baseplace evaluate examples/ur10e_machine_tending.yaml --base 0 0.2 0.5 0
#           baseplace solve | compare | map examples/ur10e_machine_tending.yaml [--method grid]
robot: ur10e
tool: {position: [0, 0, 0.2], rpy_deg: [0, 0, 0]}    # two-finger gripper: fingers 0.2 m out
moves:
  - start: {position: [0.85, 0.0, 0.75], rpy_deg: [180, 0, 0]}    # blank on the table
    goal: {position: [0.85, 0.0, 0.95], rpy_deg: [180, 0, 0]}     # lifted 0.2 m
    duration: 0.8
  - start: {position: [0.85, 0.0, 0.95], rpy_deg: [180, 0, 0]}
    goal: {position: [0.0, 0.65, 1.00], rpy_deg: [180, 0, 90]}    # in front of the open door
    duration: 1.6
  - start: {position: [0.0, 0.65, 1.00], rpy_deg: [180, 0, 90]}
    goal: {position: [0.0, 1.15, 0.82], rpy_deg: [180, 0, 90]}    # seated in the vise
    duration: 0.8
  - start: {position: [0.0, 1.15, 0.82], rpy_deg: [180, 0, 90]}
    goal: {position: [0.0, 0.65, 1.00], rpy_deg: [180, 0, 90]}    # out of the machine
    duration: 0.8
    payload: 2.0                                                   # empty: the gripper alone
  - start: {position: [0.0, 0.65, 1.00], rpy_deg: [180, 0, 90]}
    goal: {position: [0.85, 0.0, 0.75], rpy_deg: [180, 0, 0]}     # back to the next blank
    duration: 1.6
    payload: 2.0
profile: trapezoidal
payload: 10.0                  # 8 kg blank + 2 kg gripper, at the TCP
criterion: {name: energy, energy: absolute}
human: [0, 0.2, 0.5, 0]
search:
  x: "-0.6:0.04:0.44"
  y: "-0.16:0.04:0.56"
  z: 0.5
  yaw: "-180:90:90"
method: auto                   # exhaustive when this machine can afford it (about 10 s), else a certified search
cell:                          # what the arm must not touch (1 cm clearance); figures draw it
  floor: 0.0
  clearance: 0.01
  base_footprint: {radius: 0.2}   # the stand's 0.4 m plate
  obstacles:
    - {name: table, box: [0.6, 0.8, 0.7], position: [0.9, 0.0, 0.35]}        # top at 0.70 m
    - {name: machine_wall_left, box: [0.6, 0.05, 2.0], position: [-0.7, 0.825, 1.0]}
    - {name: machine_wall_right, box: [0.6, 0.05, 2.0], position: [0.7, 0.825, 1.0]}
    - {name: machine_sill, box: [0.8, 0.05, 0.6], position: [0.0, 0.825, 0.3]}   # door from 0.6 m
    - {name: machine_lintel, box: [0.8, 0.05, 0.5], position: [0.0, 0.825, 1.75]}  # ... to 1.5 m
    - {name: machine_bed, box: [1.0, 0.6, 0.6], position: [0.0, 1.2, 0.3]}
    - {name: vise, box: [0.25, 0.15, 0.12], position: [0.0, 1.15, 0.66]}     # jaws' top at 0.72 m
  keep_out:
    - {name: operator_aisle, box: [1.0, 2.0, 0.05], position: [-1.0, 0.2, 0.025]}  # x < -0.5
