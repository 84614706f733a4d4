# A parameter study of the equilateral trimer of trimer.yaml: the contact angle, the liquid volume and the
# morphology the relaxation starts from (one funicular body, or three pendular rings), at fixed volume.
# 18 static 3-D states (about 2 min on 2 cores); each row of study.csv gives the forces, the pressure, the energy and the
# morphology, and branches.csv compares the two starts at every (contact angle, volume).
#
# Run with:  phasefield study configs/study_funicular.yaml --out runs/study_funicular
# (minutes on 2 cores; run it again to resume an interrupted study)

scene: trimer.yaml
vary:
  spheres.*.contact_angle: [0, 20, 40]
  liquid.volume: [0.1, 0.2, 0.3]
  liquid.initial: [funicular, rings]
