# The Robotics Toolbox for Python 1.5.0's UR5 (models/DH/UR5.py): point masses, no inertia,
# link 6's centre of mass on joint 6's axis, so B(q) is structurally singular. A test robot
# for issue 19: forward_dynamics must be left out.
name: ur5pm
convention: standard
links:
  - {joint: revolute, d: 0.089459, alpha: pi/2, mass: 3.7, com: [0, -0.02561, 0.00193]}
  - {joint: revolute, a: -0.425, mass: 8.393, com: [0.2125, 0, 0.11336]}
  - {joint: revolute, a: -0.39225, mass: 2.275, com: [0.15, 0, 0.0265]}
  - {joint: revolute, d: 0.10915, alpha: pi/2, mass: 1.219, com: [0, -0.0018, 0.01634]}
  - {joint: revolute, d: 0.09465, alpha: -pi/2, mass: 1.219, com: [0, 0.0018, 0.01634]}
  - {joint: revolute, d: 0.0823, mass: 0.1879, com: [0, 0, -0.001159]}
