# The scene of the funicular study (funicular_study.yaml): three unit spheres with their centres on an
# equilateral triangle in the z = 0 plane, surface gaps 0.05, contact angle 20 degrees, 0.2 of liquid in one
# funicular body wetting all three.  The sweep pulls spheres 1 and 2 radially away from the centroid of the three
# centres (sphere 0 stays), in steps of 0.05, past every rupture: the bridge between the two moving spheres is lost,
# the body splits into the two rings that sphere 0 holds, and the rings break; it stops when no bridge is left.
# Once the liquid lies in separate rings, each state is the exact bridge of each ring's volume (exact_rings), and
# each ring breaks at its exact fold or antisymmetric onset.
#
# Run with:  phasefield run examples/funicular_trimer.yaml --out runs/funicular_trimer

spheres:
  - {center: [ 0.0,    1.1835681, 0], radius: 1.0, contact_angle: 20}
  - {center: [-1.025, -0.591784,  0], radius: 1.0, contact_angle: 20}
  - {center: [ 1.025, -0.591784,  0], radius: 1.0, contact_angle: 20}

liquid:
  volume: 0.2
  initial: funicular

sweep:
  move: [1, 2]
  direction: radial
  step: 0.05
  max_displacement: 1.0
  stop_at_rupture: false
  stop_when_apart: true
  exact_rings: true
