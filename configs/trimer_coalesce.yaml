# Three pendular rings coalesce into one funicular trimer as three spheres approach.
#
# Three unit spheres with their centres on an equilateral triangle in the z = 0 plane, surface gaps
# 0.2 to start with, each pair joined by its own pendular ring (0.08 of liquid per ring, contact angle
# 10 degrees).  The sweep moves all three spheres towards the centroid until they touch (every gap
# shrinks by sqrt(3) x the displacement: 0.04 per step).  Each ring keeps its own volume while the
# rings are separate; when the menisci meet in the middle of the triangle the rings merge into one
# trimer (a "coalescence" event in sweep.json, with the step at which it happens).
#
# Run with:  phasefield run configs/trimer_coalesce.yaml --out runs/trimer_coalesce

spheres:
  - {center: [ 0.0,  1.2701706, 0], radius: 1.0, contact_angle: 10}
  - {center: [ 1.1, -0.6350853, 0], radius: 1.0, contact_angle: 10}
  - {center: [-1.1, -0.6350853, 0], radius: 1.0, contact_angle: 10}

liquid:
  volume: 0.24

grid:
  cells_per_meniscus: 10     # coarse: right topology and events in minutes; use 22 for forces to ~1%

sweep:
  move: [0, 1, 2]
  direction: inward          # towards the centroid of the three centres
  step: 0.0230940            # 0.04 / sqrt(3): each gap shrinks by 0.04 per step
  max_displacement: 0.11547  # gaps 0.2 -> 0
  stop_at_rupture: false
