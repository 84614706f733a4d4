# Contact-angle hysteresis: two unit spheres whose contact lines pin between a receding angle of 30 degrees
# and an advancing angle of 50, liquid volume 0.05, pulled from gap 0.1 to 0.18 and brought back.
#
# The start is the bridge at the advancing angle.  Pulled, the lines stay pinned while the angle falls
# (40.9 and 33.8 degrees at gaps 0.11 and 0.12), then recede at 30 degrees; brought back, they pin again
# while the angle rises, and advance at 50 degrees from gap 0.13: the force on the way back is lower
# than on the way out (1.96 against 2.30 at gap 0.11), a loop.  The exact path and phasefield's, state by
# state, are in docs/validate_hysteresis.txt.  sweep.csv gives each state's lines (line0, line1: pinned,
# receding or advancing) and their angles (wall_angle0, wall_angle1).  On the (r, z) grid this takes a
# few seconds.
#
# Run with:  phasefield run configs/pull_off_hysteresis.yaml --out runs/hysteresis

spheres:
  - {center: [0, 0, -1.05], radius: 1.0, contact_angle: {advancing: 50, receding: 30}}
  - {center: [0, 0,  1.05], radius: 1.0, contact_angle: {advancing: 50, receding: 30}}

liquid:
  volume: 0.05

sweep:
  move: [1]
  direction: [0, 0, 1]
  step: 0.01
  max_displacement: 0.08
  locate_rupture: false
  return: true
