# A funicular body binding four spheres on a regular tetrahedron.
#
# Four unit spheres, every two surfaces 0.05 apart (phasefield.builders.tetrahedron_centers), contact angle
# 20 degrees, 0.4 of liquid started as one body over the four (liquid.initial: funicular; with 0.02 per
# pair, initial: rings gives six pendular rings instead).  It runs on the 3-D grid, on a quarter of the box
# (the mirror planes x = 0 and y = 0): about 10 s on 2 cores.  The forces pull every sphere towards the
# centroid and add up to zero.
#
# Run with:  phasefield run configs/tetrahedron.yaml --out runs/tetrahedron

spheres:
  - {center: [1.025, 0, -0.7247845], radius: 1.0, contact_angle: 20}
  - {center: [-1.025, 0, -0.7247845], radius: 1.0, contact_angle: 20}
  - {center: [0, 1.025, 0.7247845], radius: 1.0, contact_angle: 20}
  - {center: [0, -1.025, 0.7247845], radius: 1.0, contact_angle: 20}

liquid:
  volume: 0.4
  initial: funicular
