# A fixed joint first: the model's link 0 is the file's links[1]; the warning names the
# file's entry (it once said links[0].com, at the line of links[0]'s com).
# warn: 15:10 links[1].com beyond max(2 x the robot's size 0.2 m, 1 m) = 1 m
name: arm
links:
  - joint: fixed
    name: flange
    origin: {xyz: [0, 0, 0.1]}
    mass: 1
    com: [0, 0, 0.01]
    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}
  - joint: revolute
    name: l1
    origin: {xyz: [0, 0, 0.1], rpy: [0, pi/2, 0]}
    com: [0, 0, 150]
    mass: 2
    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.1}
