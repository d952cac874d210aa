# the helix (27.85 mm + 4 mm rod) does not fit a 30 mm shell with 2.5 mm walls
shell:
  outer_diameter_mm: 30
