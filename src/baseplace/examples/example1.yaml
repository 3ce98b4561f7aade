# Example 1 of Cárdenas Correa and Dutra (Sec. 5.1): a three-dimensional search space.
# The paper gives the search box but no numbers for P_A and P_B. The two points below are OURS,
# chosen to fit its Fig. 5: a pick at a low station on one side of the cell and a place onto a
# higher shelf across it, symmetric about the diagonal x = y, and reachable from every base of
# the search box (checked on a 6 x 6 x 6 sub-grid of both Example 1's and Example 2's boxes).
robot: paper-arm
moves:
  - start: [0.2, -1.0, 0.8]    # P_A [m]: wrist centre (no tool offset)
    goal: [-1.0, 0.2, 1.3]     # P_B [m]
    duration: 1.0              # t_f [s]: the paper gives none; docs/conventions.md fixes 1 s
profile: cubic
criterion: index-ed
# Human base: on the symmetry line x = y below the midpoint of P_A and P_B, on the floor (z = 0).
human: [-0.4, -0.4, 0]
search:
  x: "-1:0.01:0"
  y: "-1:0.01:0"
  z: "-0.5:0.01:0.5"           # 101 x 101 x 101 = 1,030,301 bases: PACS only (no exhaustive map)
method:
  name: pacs                   # the paper's parameters: MaxIt 100, n_a 5, q0 0.7, rho 0.08, xi 0.1
  seed: 0
  max_iterations: 100
  ants: 5
  q0: 0.7
  rho: 0.08
  xi: 0.1
