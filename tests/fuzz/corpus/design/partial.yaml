# Only a few keys: everything else keeps the embedded default.
rod:
  coils: 3
motor:
  speed_rps: 2.25
