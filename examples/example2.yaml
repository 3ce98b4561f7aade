# Example 2 of Cárdenas Correa and Dutra (Sec. 5.1): the same cell as Example 1 with the search
# box raised to z = 0 ... 1 m (a pedestal instead of a pit).
# P_A and P_B are OURS (the paper gives no numbers): the same points as example1.yaml, chosen to
# fit the paper's Fig. 5 and reachable from every base of the box.
robot: paper-arm
moves:
  - start: [0.2, -1.0, 0.8]    # P_A [m]
    goal: [-1.0, 0.2, 1.3]     # P_B [m]
    duration: 1.0              # t_f [s] (docs/conventions.md)
human: [-0.4, -0.4, 0]         # on the symmetry line, on the floor
search:
  x: "-1:0.01:0"
  y: "-1:0.01:0"
  z: "0:0.01:1"                # 101^3 = 1,030,301 bases
method: pacs
