# A sphere resting on two spheres that rest on a floor: a funicular body in the pore of the three, and a
# pendular ring from each lower sphere to the floor.
#
# Unit spheres every two surfaces 0.05 apart, the lower two 0.1 above the floor z = 0
# (phasefield.builders.on_wall_centers), contact angle 20 degrees on the spheres and on the floor, 0.6 of
# liquid started as one body over the three spheres (liquid.initial: funicular).  The lenses of the start
# reach the floor too: the run ends in a trimer over the spheres and two sphere-floor rings.  It runs on the
# 3-D grid, on a quarter of the box (the mirror planes x = 0 and y = 0; the floor keeps every plane that
# contains its normal): about 8 s on 2 cores.  result.json gives the force on the floor (walls[0].force);
# with the spheres' it adds up to zero.
#
# Run with:  phasefield run configs/spheres_on_wall.yaml --out runs/spheres_on_wall --render

spheres:
  - {center: [1.025, 0, 1.1], radius: 1.0, contact_angle: 20}
  - {center: [-1.025, 0, 1.1], radius: 1.0, contact_angle: 20}
  - {center: [0, 0, 2.8753521], radius: 1.0, contact_angle: 20}

walls:
  - {point: [0, 0, 0], normal: [0, 0, 1], contact_angle: 20}

liquid:
  volume: 0.6
  initial: funicular
