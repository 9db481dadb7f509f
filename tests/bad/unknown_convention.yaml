# A convention that does not exist.
# expect: 4:13 convention unknown convention 'craig' (expected standard or modified or frames)
name: arm
convention: craig
links:
  - joint: revolute
    mass: 1
