# A force-distance curve to the "default" accuracy target (about 1% in force), with an error estimate
# for every state and for the rupture: two unit spheres, contact angle 30 deg, liquid volume 0.01,
# pulled apart from gap 0.16 in steps of 0.02 until the bridge breaks.
#
# The knob picks the resolution (22 cells per meniscus) and, the spheres being coaxial, the (r, z) grid
# (grid.axisymmetric defaults to auto with an accuracy target).  The same sweep runs first at 11 cells per
# meniscus; every regular state then has error_estimate (sweep.json, sweep.csv), and the rupture is
# extrapolated to zero interface width where the fold ends both sweeps (sweep.json: accuracy.rupture).
# Measured on 2026-12-16 (2 cores, about 5 s): force errors -0.7% to -1.6% against the exact bridges, inside
# estimates of 2.7-17% (the largest next to the fold, so the run warns that the 1% target is not confirmed
# there); the rupture gap 0.2734 +- 0.0026 against the exact fold at 0.2725 (README "A sweep to an accuracy
# target").
#
# Run with:  phasefield run configs/pull_off_default_accuracy.yaml --out runs/pull_off_default_accuracy

spheres:
  - {center: [0, 0, -1.08], radius: 1.0, contact_angle: 30}
  - {center: [0, 0,  1.08], radius: 1.0, contact_angle: 30}

liquid:
  volume: 0.01

sweep:
  move: [1]
  direction: [0, 0, 1]
  step: 0.02
  max_displacement: 0.2

accuracy: default
