# 0.8-1 mm glass beads, the paper's substrate: the same values as the
# built-in preset glass-beads-1mm (SPEC §5), written out as a file to copy
# and edit.  zeta scales the generic coefficients of Li et al. (Science 2013).
name: glass-beads-1mm-file
source: "0.8-1 mm glass beads: zeta from the paper's code and refs; lambda: Agarwal et al. 2021; dh_k: sidewind terrain calibrate (MPM, 16 cells/D)"
zeta_N_per_cm3: 0.33          # paper's code and refs: 0.33 N/cm^3
C: 1.8                        # DRFM f2 constant (paper)
gamma0_deg: 13.8              # DRFM f2 angle (paper)
lambda: 1.0                   # speed correction, Agarwal et al. 2021
rho_c_kg_per_m3: 1500         # critical bulk density of the beads
dh_k: 1.0452266932963132      # dh = k v^2 / g, fitted by sidewind terrain calibrate (MPM, 16 cells/D)
dh_mode: front                # rear | front | off (SPEC §3); front is the default reading
friction_angle_deg: 24        # internal friction angle phi (angle of repose 22-25 deg); K0 = 1 - sin(phi)
wall_friction_deg: 16         # PLA on the beads, delta_w = 2/3 phi until measured (grazing faces, SPEC §3)
