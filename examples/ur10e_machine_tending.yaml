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
# torque margin on the shoulder for a heavier blank later would use pacs-t instead (see below).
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
# What the search found (baseplace 2026-12-16, two runs on a 2-core machine shared with other work:
# the times are the search itself, the command's wall time with start-up in brackets, both
# without --out; the times with --out, which also draws the figures, are under Wall times):
# - Human base: E = 365.20 J per cycle, feasible (back-down-flip), shoulder_lift peak 254.5 N m
#   (77% of its 330 N m rating), shoulder_pan at most 86 deg/s (72% of 120 deg/s).
# - Exhaustive optimum (solve --method grid: 2,052 bases in 0.45-0.73 s [1.5-1.8 s]): (0.32, 0.04,
#   0.5) (every yaw ties; the grid reports -180), E = 249.58 J: 31.7% less than the human base.
#   Configuration back-down-flip. It sits on the edge of the feasible area: shoulder_pan at
#   119 deg/s (99% of its 120 deg/s) and shoulder_lift at 288.6 N m (87% of its rating).
# - Elbow-down (both the human base and the optimum): baseplace checks no collisions, and at the
#   optimum the elbow is at (0.87, -0.20) and 0.54 m high while the blank is picked, i.e. under the
#   table top (the human base's elbow, at (0.54, -0.05) and 0.51 m, grazes the table's edge).
#   With the elbow kept up (configuration: back-up-flip, the cheapest elbow-up one) the optimum is
#   (0.20, 0.20, 0.5), E = 399.65 J: 22.4% less than the human base in that configuration
#   (514.99 J; 672 feasible bases); front-up-noflip gives (0.24, 0.12, 0.5), 411.28 J (532.24 J).
# - PACS (default parameters): (0.16, 0, 0.5), yaw 90, E = 251.43 J (31.2% less; 0.7% above the
#   optimum) after 168 distinct evaluations, 0.37-0.39 s [1.4-1.6 s].
# - PACS-T, gamma = 2 (compare): (0.12, 0.44, 0.5), E = 479.02 J but only 173.2 N m on the shoulder.
# - Feasible: 712 bases (34.7%). Out of reach: 964 (47.0%: too far from the vise or the table).
#   Rated SPEED binds at 376 (18.3%): shoulder_pan (120 deg/s) at 344 (x 0.16..0.44, y >= 0.08,
#   beside the table; up to 39% over), the elbow at 32 (x -0.16..0.04, y >= 0.44, close to the
#   door; up to 138% over: its +-180 deg range makes it turn the long way round on the reach into
#   the vise; wrist_1, the joint that bound there with a +-360 deg elbow, is up to 83% over too).
#   No joint range binds. Rated TORQUE does not bind with 10 kg: at most 91% on shoulder_lift,
#   89% on the elbow; at the human base the loaded payload can rise to 15 kg (96% on
#   shoulder_lift) and at 17.5 kg it fails with "shoulder_lift would need 5% more than its rated
#   torque" (the UR10e's rated payload is 12.5 kg).
# - Wall times: evaluate 1.1-1.2 s, solve grid 1.5-1.8 s, solve pacs 1.4-1.6 s, compare 4.8-5.5 s,
#   map 4.0-4.7 s (it always writes its figure: to out/map without --out). With --out DIR (the
#   figures; the grid also streams its costs into DIR/solve.sweep so that a stopped run resumes,
#   at the same search time): solve grid 3.1 s, solve pacs 3.2 s, compare 8.6-8.9 s.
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
method: pacs
