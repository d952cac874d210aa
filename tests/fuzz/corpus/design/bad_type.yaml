name: typo
rod:
  coils: two
