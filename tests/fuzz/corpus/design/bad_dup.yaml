shell:
  wall_mm: 2.5
  length_mm: 14
  wall_mm: 3
