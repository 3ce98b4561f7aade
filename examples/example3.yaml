# Example 3 of Cárdenas Correa and Dutra (Sec. 5.2, Figs. 8, 9, 11 and Table 2):
# a planar search space, the base on the floor (z = 0).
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
