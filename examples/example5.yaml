# Example 5 of Cárdenas Correa and Dutra (Sec. 5.2, Fig. 12 and Table 3): a quick pick-and-place
# with the two points symmetric about the cell's centre.
robot: paper-arm
moves:
  - start: [0.5, -1, 1]        # P_A [m]
    goal: [-0.5, 1, 1]         # P_B [m]
    duration: 1.0              # t_f [s] (docs/conventions.md)
# The text gives the initial base as [0.5, 0.5, 0], Table 3 as [-0.5, -0.5, 0]: we use Table 3's,
# the one the paper evaluates (docs/conventions.md).
human: [-0.5, -0.5, 0]
# Note: P_A and P_B are at the same height, so under the paper's signed energy (Eq. 5) every base on
# the perpendicular bisector of P_A P_B (the line y = x / 2 here) needs zero net work: joints 2 and 3
# end where they started and joint 1 turns in a horizontal plane. The exhaustive search finds that
# valley (index-ed 0 at [-0.92, -0.46, 0]); PACS on this grid usually does not. For the work a drive
# without regeneration really spends, use  criterion: {name: index-ed, energy: absolute}.
search:
  x: "-1:0.01:1"
  y: "-1:0.01:1"
  z: 0
method: pacs
