# sidewind design: every key, resolved (lengths mm, angles deg, motor rev/s, mass g)
name: stick-slip
rod:
  helix_angle_deg: 70.84253757959232     # helix angle alpha, deg
  coils: 1                               # number of coils n
  length_mm: 419.7015978395939           # arc length L of the helix rod, mm
  diameter_mm: 4                         # rod diameter, mm
shell:
  outer_diameter_mm: 57.09242640528828   # shell outer diameter D, mm
  length_mm: 14                          # shell length along the body, mm
  wall_mm: 2.5                           # shell wall thickness, mm
  pin_diameter_mm: 3                     # link pin diameter, mm
  clearance_mm: 0.3                      # print clearance, mm
anchor:
  slope_holes_deg: [0, 7.5, 15, 22.5, 30] # slope angles of the mounting holes, deg
  slope_deg: 12.427385547198355          # slope theta of the hole in use, deg
  foot_width_mm: 50                      # foot plate width (0 = no feet), mm
  foot_thickness_mm: 5                   # foot plate thickness, mm
  foot_below_axis_mm: 25                 # foot lower edge below the body axis, mm
motor:
  speed_rps: 3.2844393968582155          # motor speed, rev/s
  stall_torque_Nm: 0                     # stall torque (0 = no torque line), N m
  no_load_rps: 0                         # no-load speed (0 = no torque line), rev/s
mass_g: 271.95214866660535               # mass of the whole robot, g
# derived (computed from the values above; comments, not read back):
#   amplitude_mm: 21.9207
#   axial_length_mm: 396.459
#   wavelength_mm: 396.459
#   wave_speed_bound_mm_s: 441.772
#   backbone_length_mm: 408.163
#   helix_diameter_mm: 43.8413
#   inner_diameter_mm: 52.0924
#   helix_envelope_mm: 47.8413
#   min_bend_radius_mm: 181.628
#   shell_count: 29
#   slope_in_hole_set: false
