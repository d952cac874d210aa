rod:
  coils: 2
 length_mm: 350
