# A funicular trimer between three touching spheres splits as two of them are pulled away.
#
# Three touching unit spheres (centres on an equilateral triangle in the z = 0 plane) hold one
# liquid body that binds all three (0.5 of liquid, contact angle 10 degrees).  The sweep pulls
# spheres 1 and 2 radially away from the centroid.  The trimer first loses the bridge between the
# two moving spheres, then the remaining pendular rings break (each a "rupture" event in
# sweep.json, located by bisection).  At fixed volume each piece keeps its own liquid after a split.
#
# Run with:  phasefield run configs/trimer_split.yaml --out runs/trimer_split

spheres:
  - {center: [ 0.0,  1.1547005, 0], radius: 1.0, contact_angle: 10}
  - {center: [ 1.0, -0.5773503, 0], radius: 1.0, contact_angle: 10}
  - {center: [-1.0, -0.5773503, 0], radius: 1.0, contact_angle: 10}

liquid:
  volume: 0.5

grid:
  cells_per_meniscus: 10     # coarse: right topology and events in minutes; use 22 for forces to ~1%

sweep:
  move: [1, 2]
  direction: radial          # away from the centroid of the three centres
  step: 0.1
  max_displacement: 1.0
  stop_at_rupture: false
