# Example 4 of Cárdenas Correa and Dutra (Sec. 5.2, Fig. 10): a search area large enough to see the
# whole index-ed surface, with both task points inside it.
# The paper gives only the bounds ("-2 > x > 2, -2 > y > 2"), not a step. We use a 0.02 m step:
# 201 values per axis, the same 201 x 201 = 40,401 bases as Examples 3 and 5, so the exhaustive
# map stays a few seconds; a 0.01 m step would be 4 times the work for a surface that looks the same.
robot: paper-arm
moves:
  - start: [0.8, 0, 1]         # P_A [m]
    goal: [-0.8, 0, 1.15]      # P_B [m]
    duration: 1.0              # t_f [s] (docs/conventions.md)
# Human base: the "intuitive idea" the paper tests, midway between P_A and P_B.
human: [0, 0, 0]
search:
  x: "-2:0.02:2"
  y: "-2:0.02:2"
  z: 0
method: pacs
