# Closely packed poppy seeds with their own coefficient set (Li, Zhang,
# Goldman, Science 2013), the same values as the built-in preset
# poppy-seeds-cp.  An example of `coefficients:` in place of zeta.
name: poppy-seeds-cp-file
source: "Li et al. 2013 closely packed poppy seeds; C and gamma0 are placeholders until calibrated"
coefficients:                 # all nine, N/cm^3 (alpha_z: A, B terms; alpha_x: C, D terms)
  A00: 0.094
  A10: 0.092
  B11: 0.092
  B01: 0.151
  Bm11: 0.035                 # B-11
  C11: -0.039
  C01: 0.086
  Cm11: 0.018                 # C-11 (a cosine term, SPEC §3)
  D10: 0.046
C: 1.8                        # placeholder until calibrated
gamma0_deg: 13.8              # placeholder until calibrated
lambda: 1.0
rho_c_kg_per_m3: 638
dh_k: 1.0                     # dh = k v^2 / g, Agarwal et al. 2021 (not calibrated)
dh_mode: front                # rear | front | off (SPEC §3); front is the default reading
friction_angle_deg: 30        # placeholder until measured; K0 = 1 - sin(phi)
youngs_modulus_MPa: 20        # placeholder until measured (MPM calibration only)
wall_friction_deg: 20         # PLA on the seeds, delta_w = 2/3 phi until measured (grazing faces, SPEC §3)
