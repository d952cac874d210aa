name: test-own
source: "made-up coefficient set for tests"
coefficients: {A00: 0.1, A10: 0.05, B11: 0.06, B01: 0.12, Bm11: 0.02, C11: -0.03, C01: 0.07, Cm11: 0.004, D10: 0.03}
C: 2.5
gamma0_deg: 12.5
rho_c_kg_per_m3: 1234.5
dh_mode: front
