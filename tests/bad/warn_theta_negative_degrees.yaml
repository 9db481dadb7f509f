# theta: -45 is in degrees.
# warn: 7:12 links[0].theta for -45 degrees write -pi/4
name: arm
links:
  - joint: revolute
    a: 0.3
    theta: -45
    mass: 1
    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}
