# The paper's robot in the 22.5 deg hole at 2 rev/s (other keys: defaults).
name: slope22
anchor:
  slope_deg: 22.5
motor:
  speed_rps: 2
