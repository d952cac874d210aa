rod:
  length_mm: -350
