# The funicular study at fixed volume (after Wang et al., Powder Technology 305 (2017) 89-98): the trimer of
# funicular_trimer.yaml pulled apart, over the contact angle, the volume of liquid, the morphology the relaxation
# starts from (one funicular body, or three pendular rings holding the same total volume) and the motion (spheres
# 1 and 2 away from the centroid with sphere 0 fixed, or all three).  Each point is a sweep to the last rupture.
#
# Run with:  phasefield study examples/funicular_study.yaml --out runs/funicular_study
# then:      python examples/funicular_study.py --study runs/funicular_study   (figures, fitted rupture criterion)
# Resumable: the same command on the same folder runs only the points not yet finished.

scene: funicular_trimer.yaml
vary:
  spheres.*.contact_angle: [0, 20, 40]
  liquid.volume: [0.1, 0.2, 0.3]
  liquid.initial: [funicular, rings]
  sweep.move: [[1, 2], [0, 1, 2]]
