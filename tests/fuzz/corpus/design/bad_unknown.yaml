rod:
  coils: 2
  helix_angel_deg: 60
