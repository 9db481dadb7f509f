# The Robotics Toolbox for Python 1.5.0's UR3 (models/DH/UR3.py): point masses, no inertia,
# link 6's centre of mass on joint 6's axis, so B(q) is structurally singular (joint 6
# moves no inertia). A test robot for issue 19: forward_dynamics must be left out.
name: ur3pm
convention: standard
links:
  - {joint: revolute, d: 0.1519, alpha: pi/2, mass: 2.0, com: [0, -0.02, 0]}
  - {joint: revolute, a: -0.24365, mass: 3.42, com: [0.13, 0, 0.1157]}
  - {joint: revolute, a: -0.21325, mass: 1.26, com: [0.05, 0, 0.0238]}
  - {joint: revolute, d: 0.11235, alpha: pi/2, mass: 0.8, com: [0, 0, 0.01]}
  - {joint: revolute, d: 0.08535, alpha: -pi/2, mass: 0.8, com: [0, 0, 0.01]}
  - {joint: revolute, d: 0.0819, mass: 0.35, com: [0, 0, -0.02]}
