# Example 3 of Cárdenas Correa and Dutra in a cell: the same arm, move and search space as
# example3.yaml, with the base on a floor at z = 0, a table under P_A and a crate beside the
# path. The paper has no cell: this variant shows what one changes.
#
# The arm's collision geometry: capsules of 0.05 m radius around its bars (the 1 m column, the
# upper arm and the forearm; the wrist is the sphere that ends the forearm). The column stands on
# the floor and is not checked against it; every other link stays 1 cm clear of the floor, the
# table and the crate, and the links clear of each other (the pairs chosen automatically).
#
# What the search finds (baseplace 2026-12-16, a 2-core machine shared with other work):
# - Human base (0, 0, 0): index-ed 58.70 J, back-up. front-down (58.24 J without the cell) puts
#   the forearm into the table at P_A: "forearm hits table in move 1 at t = 0.00 s".
# - Exhaustive optimum (solve --method grid, 40,401 bases in 2.8-2.9 s; 1.7 s without the cell):
#   (0.51, 0.81, 0), 21.015 J, front-up, as without the cell: its forearm passes 4.7 cm above the
#   table. 60.8% below the human base.
# - PACS (the paper's parameters, seed 0): (0.02, 0.46, 0), 23.03 J after 234 evaluations.
# - Feasible: 19,027 bases (47.1%; 60.4% without the cell). Out of reach 15,983 as before; the
#   crate and the table take the rest: the forearm hits the crate at 2,279 bases, the base stands
#   in the crate at 1,302 or in the table at 612, the column touches the crate at 631 or the table
#   at 332, the forearm hits the table at 235. `baseplace map` cross-hatches them.
robot: paper-arm
moves:
  - start: [1.2, 0.8, 0.6]     # P_A [m]: wrist centre
    goal: [1.4, -0.6, 1.2]     # P_B [m]
    duration: 1.0              # t_f [s]: the paper gives none; docs/conventions.md fixes 1 s
profile: cubic
criterion: index-ed            # PACS; `baseplace compare` adds PACS-T at gamma = 0, 1, 2, 4
human: [0, 0, 0]               # the paper's initial base O
search:
  x: "-1:0.01:1"               # 201 values: 201 x 201 = 40,401 bases
  y: "-1:0.01:1"
  z: 0
method:
  name: pacs                   # the paper's parameters (Sec. 5)
  seed: 0
  max_iterations: 100
  ants: 5
  q0: 0.7
  rho: 0.08
  xi: 0.1
cell:
  floor: 0.0
  clearance: 0.01
  obstacles:
    - {name: table, box: [0.6, 0.6, 0.5], position: [1.2, 0.8, 0.25]}     # top 0.1 m below P_A
    - {name: crate, box: [0.4, 0.4, 0.9], position: [0.9, 0.1, 0.45]}        # beside the path
