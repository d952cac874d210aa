zeta_N_per_cm3: 0.41
lambda: 0.5
dh_k: 0.75
dh_mode: "off"
