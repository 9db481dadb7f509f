# alpha: 90 is in degrees: dyngen reads radians, so it is far more than a full turn.
# warn: 6:12 links[0].alpha for 90 degrees write pi/2
name: arm
links:
  - joint: revolute
    alpha: 90
    mass: 1
    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}
