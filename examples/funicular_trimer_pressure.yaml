# The scene of the funicular study at fixed pressure (funicular_study_pressure.yaml): the trimer of
# funicular_trimer.yaml (three unit spheres on an equilateral triangle, surface gaps 0.05, contact angle 20
# degrees) with its liquid held at a Laplace pressure of -4.5 (a suction of 4.5 surface tensions per radius)
# by a reservoir, starting as one funicular body.  Spheres 1 and 2 are pulled radially away from the centroid
# in steps of 0.05 past every rupture; once the liquid lies in separate rings, each is the exact bridge at that
# pressure (exact_rings), and a broken ring's liquid leaves for the reservoir.
#
# Run with:  phasefield run examples/funicular_trimer_pressure.yaml --out runs/funicular_trimer_pressure

spheres:
  - {center: [ 0.0,    1.1835681, 0], radius: 1.0, contact_angle: 20}
  - {center: [-1.025, -0.591784,  0], radius: 1.0, contact_angle: 20}
  - {center: [ 1.025, -0.591784,  0], radius: 1.0, contact_angle: 20}

liquid:
  pressure: -4.5
  initial: funicular

sweep:
  move: [1, 2]
  direction: radial
  step: 0.05
  max_displacement: 1.0
  stop_at_rupture: false
  stop_when_apart: true
  exact_rings: true
