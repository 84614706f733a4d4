# The pendular bridge of configs/pendular.yaml, to the "accurate" target (about 0.3% in force) on the
# axisymmetric (r, z) grid: two coaxial spheres need only the meridian plane.  The knob picks that grid
# itself (with an accuracy target grid.axisymmetric defaults to auto); grid.axisymmetric: false would
# keep the scene on the 3-D grid.
#
# The run solves at 160 and at 80 cells per meniscus length (3 cells across the interface) and reports
# the error estimate of the 160-cell values in result.json ("accuracy"); the shape is measured on the
# 160-cell field (contact angle 30.18 deg, section force -0.03%).  It takes about 5 s (force -0.002%,
# pressure -0.09% from the exact bridge).  The estimate,
# a two-grid convergence index with a safety factor of 3, is 0.31% for the force, just above the 0.3%
# target: the run warns that the target is not confirmed (README "The accuracy knob").
#
# Run with:  phasefield run configs/pendular_accurate.yaml --out runs/pendular_accurate --render

spheres:
  - {center: [0, 0, -1.05], radius: 1.0, contact_angle: 30}
  - {center: [0, 0,  1.05], radius: 1.0, contact_angle: 30}

liquid:
  volume: 0.05

accuracy: accurate
