# A vertical pendular bridge under gravity, in SI units: water between two glass beads of radius 0.93 mm
# (the reference study's beads), the upper bead 0.093 mm above the lower (a gap of 0.1 R), contact angle 30
# degrees, 4.0e-11 m^3 of water (0.05 R^3).  The Bond number rho g R^2 / sigma is 0.116: the upper bead holds
# the liquid's weight, so its force exceeds the lower bead's by rho g V = 3.9e-7 N.  Forces come out in
# newtons, the Laplace pressure in pascals (given at the reference point, the middle of the two centres).
#
# Run with:  phasefield run configs/pendular_gravity.yaml --out runs/pendular_gravity

spheres:
  - {center: [0, 0, -0.97650e-3], radius: 0.93e-3, contact_angle: 30}
  - {center: [0, 0,  0.97650e-3], radius: 0.93e-3, contact_angle: 30}

liquid:
  volume: 4.0219e-11

surface_tension: 0.0728

gravity:
  acceleration: [0, 0, -9.81]
  density: 998.0
