# Two unit spheres (contact angle 60 degrees, liquid volume 0.01) pulled apart until the bridge breaks,
# on the axisymmetric (r, z) grid: the upper sphere moves along the common axis in steps of 0.02 from
# gap 0.05, and the rupture is bisected to step / 64.
#
# This bridge breaks before its fold (gap 0.359): from gap 0.313 on the symmetric bridge is a saddle
# and liquid runs onto one sphere (README "Where a pulled bridge breaks").  The sweep takes about
# 15 s; the 3-D grid takes minutes for the same pull.
#
# Run with:  phasefield run configs/pull_off_axisymmetric.yaml --out runs/pull_off

spheres:
  - {center: [0, 0, -1.025], radius: 1.0, contact_angle: 60}
  - {center: [0, 0,  1.025], radius: 1.0, contact_angle: 60}

liquid:
  volume: 0.01

grid:
  axisymmetric: true
  cells_per_meniscus: 14

sweep:
  move: [1]
  direction: [0, 0, 1]
  step: 0.02
  max_displacement: 0.4
