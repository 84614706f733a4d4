# The funicular study at fixed volume (after Wang et al., Powder Technology 305 (2017) 89-98): the trimer of
# funicular_trimer.yaml pulled apart, over the contact angle, the volume of liquid, the morphology the relaxation
# starts from (one funicular body, or three pendular rings holding the same total volume) and the motion (spheres
# 1 and 2 away from the centroid with sphere 0 fixed, or all three).  Each point is a sweep to the last rupture.
#
# Run with:  phasefield study examples/funicular_study.yaml --out runs/funicular_study
# then:      python examples/funicular_study.py --study runs/funicular_study   (figures, fitted rupture criterion)
# Resumable: the same command on the same folder runs only the points not yet finished.

#
# The points run in the order of this product, the first key slowest: the motion of the figures first, and the
# complete wetting of 0 degrees (whose films make the largest boxes) last.

scene: funicular_trimer.yaml
vary:
  sweep.move: [[1, 2], [0, 1, 2]]
  spheres.*.contact_angle: [20, 40, 0]
  liquid.volume: [0.1, 0.2, 0.3]
  liquid.initial: [funicular, rings]
