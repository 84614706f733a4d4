# A funicular body binding five spheres on a square pyramid (a pentamer).
#
# Four unit spheres on a square and a fifth on top, every neighbour's surface 0.05 away (eight close pairs;
# the base's diagonals are not close; phasefield.builders.pyramid_centers), contact angle 20 degrees, 1.2 of
# liquid started as one body (liquid.initial: funicular).  With 0.5 the same start drains into eight
# pendular rings (the run says so in a warning).  It runs on the 3-D grid, on a quarter of the box (the
# mirror planes x = 0 and y = 0): about 11 s on 2 cores.
#
# Run with:  phasefield run configs/pyramid.yaml --out runs/pyramid

spheres:
  - {center: [1.025, 1.025, 0], radius: 1.0, contact_angle: 20}
  - {center: [-1.025, 1.025, 0], radius: 1.0, contact_angle: 20}
  - {center: [-1.025, -1.025, 0], radius: 1.0, contact_angle: 20}
  - {center: [1.025, -1.025, 0], radius: 1.0, contact_angle: 20}
  - {center: [0, 0, 1.4495689], radius: 1.0, contact_angle: 20}

liquid:
  volume: 1.2
  initial: funicular
