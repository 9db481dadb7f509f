# The Robotics Toolbox's IRB 140 link 2: a centre of mass scaled by 1e3 instead of 1e-3.
# warn: 10:10 links[1].com outside any plausible link
name: irb140
links:
  - {joint: revolute, a: 0.07, alpha: -pi/2, d: 0.352, mass: 34.655, com: [0, 0, 0], inertia: {ixx: 0.5, iyy: 0.5, izz: 0.5}}
  - joint: revolute
    a: 0.36
    mass: 15.994
    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}
    com: [0.058, 0.198e3, 0]
