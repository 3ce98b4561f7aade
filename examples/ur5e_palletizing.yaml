# UR5e palletizing: 3 kg boxes from the end of a conveyor onto a pallet, one box per cycle.
#
# The cell (world frame: floor at z = 0, metres). The conveyor ends at y = +0.5 with the box's top
# face at z = 0.75; a half-height pallet stands at y = -0.55 with its current layer (two layers of
# boxes) putting a placed box's top face at z = 0.30; the UR5e stands between them on a 0.5 m
# pedestal (base plate at z = 0.5). A suction gripper is mounted on the flange: the task points are
# its TOOL CENTRE POINT (the cup face, 0.15 m along the flange axis: `tool:`), each a full pose
# with the tool pointing down (roll 180 deg); the box is turned 90 deg about the vertical on its way
# to the pallet (yaw 0 -> 90). The cycle: pick -> lift 0.15 m -> above the pallet slot -> place ->
# back to the pick (4.4 s). One representative slot (the middle of the near half of the pallet)
# stands for the pattern.
#
# Profile: trapezoidal, what a UR's movej does. Payload (a point mass at the TCP): 4 kg = the 3 kg
# box plus the ~1 kg gripper on the three loaded moves; 1 kg (the gripper alone) on the empty move
# back to the conveyor (`payload:` of that move).
#
# Criterion: energy with energy: absolute, i.e. sum over the joints of the integral of |tau qd|:
# the UR's drives burn braking energy in a resistor instead of returning it to the supply, so the
# signed work of the paper (which lets braking pay for accelerating) would understate the bill.
#
# Human base: midway between the conveyor end and the pallet slot, facing along +x, where one would
# put it by eye: (0, 0, 0.5), yaw 0.
#
# Search: x -0.6..0.6 m every 0.03 m (41), y -0.2..0.2 m every 0.02 m (21: the pedestal must stay
# clear of the conveyor and the pallet), z fixed by the pedestal, yaw every 90 deg (4): 3,444
# bases. The built-in UR5e takes its masses, inertias and limits from UR's ROS 2 description:
# every joint has a +-360 deg range except the elbow (+-180 deg), and the +-360 deg joints move
# the short way. A base yaw only adds to shoulder_pan, whose +-360 deg range absorbs any yaw, so
# the yaw changes nothing physical: the four yaws give the same feasibility (the same reason and
# limiting joint at every infeasible base) and the same energy (to 4e-15 relative) at every (x, y)
# (checked over the whole grid, each yaw evaluated on its own). The yaw axis is kept as that check;
# baseplace computes the dynamics once for bases that differ by their yaw alone, so it costs about
# 2x the search time (0.5 s with the yaw fixed), not 4x.
#
# The cell (`cell:` below): the floor, the conveyor (belt at 0.65 m, from y = 0.35 on) with the
# boxes queued behind the pick, the pallet with its first layer and the far half of the second,
# and the pedestal's 0.3 m plate; links stay 1 cm clear of all of it. The task points are the
# suction cup's; the cup itself is not part of the arm's geometry (it ends at the flange).
#
# What the search found (baseplace 2026-12-16, two runs on a 2-core machine shared with other work:
# the times are the search itself, the command's wall time with start-up in brackets, both
# without --out):
# - Human base: E = 174.95 J per cycle, feasible (back-up-flip); the swings drive shoulder_pan at
#   up to 174 deg/s, 97% of the UR5e's rated 180 deg/s; shoulder_lift peaks at 73.8 N m (49%).
#   Nearest approach: 6.1 cm between forearm_link and wrist_2_link; the cell is further away.
# - Exhaustive optimum (solve --method grid: 3,444 bases in 1.1-1.2 s [2.6-2.9 s]): (-0.27, -0.10,
#   0.5), E = 155.93 J, 10.9% less than the human base (front-up-noflip; every yaw ties, the grid
#   reports -180). shoulder_pan then peaks at 120 deg/s (67%), wrist_3 at 169 deg/s (94%). The map
#   has two valleys, one either side of the conveyor-pallet line: x ~ -0.27 and x ~ +0.42
#   ((0.42, 0, 0.5): 155.94 J, back-up-flip), with the infeasible shoulder_pan strip between them.
#   The cell changes neither: no link comes within 1 cm of the conveyor or the pallet from any base
#   the pedestal can stand on.
# - solve (method auto, this file's): the whole space, as this machine evaluates its 3,444 bases
#   in well under 10 s: the exhaustive optimum above, certified exact, in 1.0-1.3 s [2.8-3.0 s].
# - PACS (default parameters): (0.42, 0, 0.5), yaw 90, E = 155.94 J (10.9% less; 0.009% above the
#   optimum, in the other valley) after 215 distinct evaluations, 0.45-0.94 s [1.6-2.2 s].
# - PACS-T trades energy for shoulder torque: gamma = 1 (compare) finds (-0.06, -0.10, 0.5),
#   162.39 J with 66.2 N m peak on shoulder_lift instead of the energy optimum's 78.7 N m.
# - Feasible: 2,208 bases (64.1%). The pedestal stands in the pallet at 148 bases (y = -0.2) and
#   in the conveyor at 84 (y = 0.2). Out of reach: 552 (the corners of the box). Rated SPEED binds
#   at 452 (13.1%): wrist_3 at 308 (x -0.54..-0.36: it turns the swing plus the box's 90 deg; up to
#   7% over) and shoulder_pan at 144 (a strip x 0.03..0.12 across the conveyor-pallet line, where
#   the swing nears 180 deg; up to 5% over), the same bases at every yaw. No joint range binds.
#   Rated TORQUE never binds with 4 kg: at most 74% of shoulder_lift's 150 N m.
# - Evaluate takes 1.5 s wall.
#
# Commands: baseplace evaluate examples/ur5e_palletizing.yaml --base 0 0 0.5 0
#           baseplace solve | compare | map examples/ur5e_palletizing.yaml [--method grid]
robot: ur5e
tool: {position: [0, 0, 0.15], rpy_deg: [0, 0, 0]}   # suction gripper: cup 0.15 m from the flange
moves:
  - start: {position: [0.0, 0.50, 0.75], rpy_deg: [180, 0, 0]}     # pick: cup on the box's top face
    goal: {position: [0.0, 0.50, 0.90], rpy_deg: [180, 0, 0]}      # lifted 0.15 m
    duration: 0.6
  - start: {position: [0.0, 0.50, 0.90], rpy_deg: [180, 0, 0]}
    goal: {position: [0.15, -0.55, 0.55], rpy_deg: [180, 0, 90]}   # above the pallet slot
    duration: 1.4
  - start: {position: [0.15, -0.55, 0.55], rpy_deg: [180, 0, 90]}
    goal: {position: [0.15, -0.55, 0.30], rpy_deg: [180, 0, 90]}   # placed on layer 2
    duration: 0.8
  - start: {position: [0.15, -0.55, 0.30], rpy_deg: [180, 0, 90]}
    goal: {position: [0.0, 0.50, 0.75], rpy_deg: [180, 0, 0]}      # back to the next pick
    duration: 1.6
    payload: 1.0                                                    # empty: the gripper alone
profile: trapezoidal
payload: 4.0                   # 3 kg box + 1 kg suction gripper, at the TCP
criterion: {name: energy, energy: absolute}
human: [0, 0, 0.5, 0]
search:
  x: "-0.6:0.03:0.6"
  y: "-0.2:0.02:0.2"
  z: 0.5
  yaw: "-180:90:90"
method: auto                   # exhaustive when this machine can afford it (about 10 s), else a certified search
cell:                          # what the arm must not touch (1 cm clearance); figures draw it
  floor: 0.0
  clearance: 0.01
  base_footprint: {radius: 0.15}  # the pedestal's 0.3 m plate
  obstacles:
    - {name: conveyor, box: [0.5, 1.65, 0.65], position: [0.0, 1.175, 0.325]}  # belt at 0.65 m
    - {name: queued_boxes, box: [0.3, 1.2, 0.1], position: [0.0, 1.35, 0.70]}  # behind the pick
    - {name: pallet_layer_1, box: [1.2, 0.8, 0.2], position: [0.15, -0.75, 0.10]}
    - {name: pallet_far_half, box: [1.2, 0.4, 0.1], position: [0.15, -0.95, 0.25]}  # layer 2
