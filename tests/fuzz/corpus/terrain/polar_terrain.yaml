# sidewind terrain: every key, resolved (zeta and coefficients in N/cm^3)
name: glass-beads-1mm
source: "0.8-1 mm glass beads: zeta from the paper's code and refs; lambda, k from Agarwal et al. 2021 (DRFT)"
zeta_N_per_cm3: 0.33                     # scales the generic coefficients of Li et al. 2013
C: 1.8                                   # DRFM f2 constant
gamma0_deg: 13.8                         # DRFM f2 angle gamma0, deg
lambda: 1                                # speed-correction factor
rho_c_kg_per_m3: 1500                    # critical bulk density, kg/m^3
dh_k: 1                                  # k of the terrain correction dh = k v^2 / g
dh_mode: "rear"                          # rear, front or off
# derived: coefficients = zeta x generic set, N/cm^3 (comments, not read back):
#   A00: 0.06798
#   A10: 0.05577
#   B11: 0.06996
#   B01: 0.11814
#   Bm11: 0.01815
#   C11: -0.04092
#   C01: 0.08349
#   Cm11: 0.00231
#   D10: 0.02904
