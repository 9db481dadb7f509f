# A huge exponent must be refused quickly, not expanded into a 100-million-digit integer.
# expect: 8:11 links[0].mass '1e99999999'
# max-cpu-seconds: 3
# (once a crash or a misleading message; kept as a regression case)
name: arm
links:
  - joint: revolute
    mass: 1e99999999
