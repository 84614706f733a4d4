# The pendular bridge of configs/pendular.yaml, to the "accurate" target (about 0.3% in force) on the
# axisymmetric (r, z) grid: two coaxial spheres need only the meridian plane.
#
# The run solves at 80 and at 40 cells per meniscus length (3 cells across the interface), extrapolates
# force and pressure, and reports the error estimate in result.json ("accuracy").  It takes about 3 s
# (force +0.06%, pressure -0.26% from the exact bridge).
#
# Run with:  phasefield run configs/pendular_accurate.yaml --out runs/pendular_accurate --render

spheres:
  - {center: [0, 0, -1.05], radius: 1.0, contact_angle: 30}
  - {center: [0, 0,  1.05], radius: 1.0, contact_angle: 30}

liquid:
  volume: 0.05

grid:
  axisymmetric: true

accuracy: accurate
