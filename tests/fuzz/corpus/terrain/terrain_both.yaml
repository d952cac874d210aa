name: both
zeta_N_per_cm3: 0.33
coefficients:
  A00: 0.1
