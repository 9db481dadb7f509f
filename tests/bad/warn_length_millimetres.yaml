# d: 400 is in millimetres (and so is a: 350).
# warn: 7:8 links[0].d if it is in millimetres, write 0.4
# warn: 11:8 links[1].a if it is in millimetres, write 0.35
name: arm
links:
  - joint: revolute
    d: 400
    mass: 1
    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}
  - joint: revolute
    a: 350
    mass: 1
    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}
