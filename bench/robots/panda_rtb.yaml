# Franka Emika Panda, 7 revolute joints: the Robotics Toolbox for Python's parameter set
#
# Source:     Robotics Toolbox for Python (Peter Corke, Jesse Haviland), PyPI
#             roboticstoolbox-python 1.5.0, file roboticstoolbox/models/DH/Panda.py
#             (class Panda, authors Samuel Drew and Peter Corke; reference given there:
#             frankaemika.github.io/docs/control_parameters.html). MIT License,
#             Copyright (c) 2020 jhavl. The numbers below are copied from that file.
#             Version 1.1.1's file has the same table, masses and inertias but no r
#             (centres of mass, then RTB's default 0): 1.5.0's is the complete set, the
#             one the performance issue measured (tau 758, C qd + G 792 instructions).
# Convention: modified DH (RevoluteMDH: A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i) Tz(d_i)),
#             the same kinematic table as robots/panda.yaml except d_7 = 0.107 m (the
#             flange, which RTB puts in link 7's row: link frame 7 is the flange frame).
# Inertial:   RTB's Link(I=[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]) builds the tensor
#             [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]] (robot/Link.py, the I
#             setter): tensor elements about the centre of mass, axes of link frame i, as
#             dyngen's inertia keys are; note the order differs (5th is Iyz, 6th Ixz).
#             r, the centre of mass, is in link frame i (Link.r): dyngen's com.
#             G = 1 and no Jm, B, Tc: no motor inertia, no friction.
# Not included: the tool, transl(0, 0, 0.103) trotz(-pi/4) after the flange: a fixed
#             transform, not a joint. Gravity: RTB's default, 9.81 m/s^2 along -z.
# Units:      m, rad, kg, kg m^2.
# Why here:   a second, public parameter set of the same arm for bench/compare.py (the
#             issue-16 targets hold on every Panda parameter set); symbol prefix panda_rtb.

name: panda_rtb
convention: modified
gravity: [0, 0, -9.81]

links:
  - joint: revolute          # 1
    a: 0
    alpha: 0
    d: 0.333
    mass: 4.970684
    com: [3.875e-03, 2.081e-03, 0]
    inertia: {ixx: 7.03370e-01, iyy: 7.06610e-01, izz: 9.11700e-03, ixy: -1.39000e-04, iyz: 1.91690e-02, ixz: 6.77200e-03}

  - joint: revolute          # 2
    a: 0
    alpha: -pi/2
    d: 0
    mass: 0.646926
    com: [-3.141e-03, -2.872e-02, 3.495e-03]
    inertia: {ixx: 7.96200e-03, iyy: 2.81100e-02, izz: 2.59950e-02, ixy: -3.92500e-03, iyz: 7.04000e-04, ixz: 1.02540e-02}

  - joint: revolute          # 3
    a: 0
    alpha: pi/2
    d: 0.316
    mass: 3.228604
    com: [2.7518e-02, 3.9252e-02, -6.6502e-02]
    inertia: {ixx: 3.72420e-02, iyy: 3.61550e-02, izz: 1.08300e-02, ixy: -4.76100e-03, iyz: -1.28050e-02, ixz: -1.13960e-02}

  - joint: revolute          # 4
    a: 0.0825
    alpha: pi/2
    d: 0
    mass: 3.587895
    com: [-5.317e-02, 1.04419e-01, 2.7454e-02]
    inertia: {ixx: 2.58530e-02, iyy: 1.95520e-02, izz: 2.83230e-02, ixy: 7.79600e-03, iyz: 8.64100e-03, ixz: -1.33200e-03}

  - joint: revolute          # 5
    a: -0.0825
    alpha: -pi/2
    d: 0.384
    mass: 1.225946
    com: [-1.1953e-02, 4.1065e-02, -3.8437e-02]
    inertia: {ixx: 3.55490e-02, iyy: 2.94740e-02, izz: 8.62700e-03, ixy: -2.11700e-03, iyz: 2.29000e-04, ixz: -4.03700e-03}

  - joint: revolute          # 6
    a: 0
    alpha: pi/2
    d: 0
    mass: 1.666555
    com: [6.0149e-02, -1.4117e-02, -1.0517e-02]
    inertia: {ixx: 1.96400e-03, iyy: 4.35400e-03, izz: 5.43300e-03, ixy: 1.09000e-04, iyz: 3.41000e-04, ixz: -1.15800e-03}

  - joint: revolute          # 7
    a: 0.088
    alpha: pi/2
    d: 0.107
    mass: 7.35522e-01
    com: [1.0517e-02, -4.252e-03, -4.5403e-02]
    inertia: {ixx: 1.25160e-02, iyy: 1.00270e-02, izz: 4.81500e-03, ixy: -4.28000e-04, iyz: -7.41000e-04, ixz: -1.19600e-03}
