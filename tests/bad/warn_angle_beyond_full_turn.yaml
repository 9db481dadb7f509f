# alpha: 7.5 is beyond 2 pi, not a multiple of 15 degrees: the message converts it.
# warn: 6:12 links[0].alpha if it is in degrees, write 0.1309
name: arm
links:
  - joint: revolute
    alpha: 7.5
    mass: 1
    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}
