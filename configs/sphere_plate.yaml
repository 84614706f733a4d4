# A pendular bridge between a sphere and a flat plate, the geometry of many pull-off experiments.
#
# A unit sphere (contact angle 30 deg) 0.05 above the plate z = 0 (contact angle 40 deg) holds V = 0.025.
# The wall is the solid half-space below its point, on the side opposite its normal; the normal points
# into the fluid.  A sphere above a wall normal to the line through its centre is a coaxial scene: it runs
# on the (r, z) grid in about a second (force -0.71%, pressure -0.49% from the exact bridge of
# phasefield.exact.plate; docs/validation.md, "Flat walls").  result.json gives the force on the wall,
# walls[0].force, beside the sphere's: the two balance.
#
# Run with:  phasefield run configs/sphere_plate.yaml --out runs/sphere_plate

spheres:
  - {center: [0, 0, 1.05], radius: 1.0, contact_angle: 30}

walls:
  - {point: [0, 0, 0], normal: [0, 0, 1], contact_angle: 40}   # a point on the plate, its normal into the fluid

liquid:
  volume: 0.025
