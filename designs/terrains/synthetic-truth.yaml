# The known truth of the shipped synthetic experiments
# (designs/experiments-synthetic.csv, made by examples/experiments_synth.c):
# glass-beads-1mm with C, gamma0 and dh_k moved to other plausible values,
# so that a fit started from glass-beads-1mm has something to recover.
# Not a measured substrate: do not use it for predictions.
name: synthetic-truth
source: "SYNTHETIC: the known truth of designs/experiments-synthetic.csv; glass-beads-1mm with C 2.4, gamma0_deg 18, dh_k 0.7"
zeta_N_per_cm3: 0.33          # as glass-beads-1mm
C: 2.4                        # moved from 1.8 (the truth a fit should recover)
gamma0_deg: 18                # moved from 13.8 (the truth a fit should recover)
lambda: 1.0                   # as glass-beads-1mm
rho_c_kg_per_m3: 1500         # as glass-beads-1mm
dh_k: 0.7                     # moved from 1.0452266932963132 (the truth a fit should recover)
dh_mode: front                # as glass-beads-1mm
friction_angle_deg: 24        # as glass-beads-1mm
wall_friction_deg: 16         # as glass-beads-1mm
