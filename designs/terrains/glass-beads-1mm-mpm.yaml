# Glass beads with dh_k fitted by the MPM calibration (docs/mpm.md), written by
#   sidewind terrain calibrate glass-beads-1mm -o designs/terrains/glass-beads-1mm-mpm.yaml
# (default resolution, 16 cells per diameter; 192 s on 2 loaded cores).
# Edited since: dh_mode front and wall_friction_deg, the preset's reading
# and grazing-face key (the fit of dh_k does not depend on either); the
# built-in preset glass-beads-1mm now carries this dh_k.
# sidewind terrain: every key, resolved (zeta and coefficients in N/cm^3)
name: glass-beads-1mm-mpm
source: "dh_k: sidewind MPM calibration (intercept fit, 5 speeds, D 40 mm); 0.8-1 mm glass beads: zeta from the paper's code and refs; lambda, k from Agarwal et al. 202"
zeta_N_per_cm3: 0.33                     # scales the generic coefficients of Li et al. 2013
C: 1.8                                   # DRFM f2 constant
gamma0_deg: 13.8                         # DRFM f2 angle gamma0, deg
lambda: 1                                # speed-correction factor
rho_c_kg_per_m3: 1500                    # critical bulk density, kg/m^3
dh_k: 1.0452266932963132                 # k of the terrain correction dh = k v^2 / g
friction_angle_deg: 24                   # Drucker-Prager friction angle, deg
youngs_modulus_MPa: 50                   # Young's modulus of the bed, MPa
poisson_ratio: 0.3                       # Poisson ratio of the bed
wall_friction_deg: 16                    # wall friction angle of a printed part on the bed, deg
dh_mode: "front"                         # rear, front or off
dh_k_residual_mm: 2.017386880769309      # RMS residual of the MPM fit of dh_k, mm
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
