# A fixed joint merged away: the model has only l1's frame composed with it (rpy within
# pi), so its degree angle and millimetre offset are checked as written, where written.
# warn: 12:44 links[0].origin.rpy[2] for 90 degrees write pi/2
# warn: 12:26 links[0].origin.xyz[2] if it is in millimetres, write 0.1
# warn: 16:38 links[1].origin.rpy[0] for -45 degrees write -pi/4
name: arm
base: world
links:
  - joint: fixed
    name: base
    parent: world
    origin: {xyz: [0, 0, 100], rpy: [0, 0, 90]}
  - joint: revolute
    name: l1
    parent: base
    origin: {xyz: [0, 0, 0.1], rpy: [-45, 0, 0]}
    mass: 2
    com: [0, 0, 0.05]
    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}
