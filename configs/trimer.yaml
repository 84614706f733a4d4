# A funicular trimer: one liquid body binding three spheres.
#
# Three unit spheres with their centres on an equilateral triangle in the z = 0 plane, surface gaps 0.05,
# contact angle 20 degrees, 0.3 of liquid in one body that wets all three (the case of
# validation/compare_evolver_trimer.py, whose Surface Evolver model gives a force of 8.184 on each sphere,
# towards the centroid, and a Laplace pressure of -3.903).  It runs on the 3-D grid (no axis), on a quarter
# of the box (the mirror planes z = 0 and x = 0).
#
# Run with:  phasefield run configs/trimer.yaml --out runs/trimer

spheres:
  - {center: [ 0.0,    1.1835681, 0], radius: 1.0, contact_angle: 20}
  - {center: [-1.025, -0.591784,  0], radius: 1.0, contact_angle: 20}
  - {center: [ 1.025, -0.591784,  0], radius: 1.0, contact_angle: 20}

liquid:
  volume: 0.3
