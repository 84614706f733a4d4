# The funicular study at fixed pressure (after Wang et al., Powder Technology 305 (2017) 89-98, at constant
# mean curvature): the trimer of funicular_trimer_pressure.yaml pulled apart (spheres 1 and 2 away from the
# centroid, sphere 0 fixed) with its liquid at a fixed Laplace pressure, over the contact angle, the pressure
# and the morphology the relaxation starts from (one funicular body, or three pendular rings at the same
# pressure).  Each point is a sweep to the last rupture.
#
# Run with:  phasefield study examples/funicular_study_pressure.yaml --out runs/funicular_study_pressure
# Resumable: the same command on the same folder runs only the points not yet finished.

scene: funicular_trimer_pressure.yaml
vary:
  spheres.*.contact_angle: [0, 20, 40]
  liquid.pressure: [-3.0, -4.5, -6.0]
  liquid.initial: [funicular, rings]
