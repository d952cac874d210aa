# sidewind design: every key, resolved (lengths mm, angles deg, motor rev/s, mass g)
name: polar-case
rod:
  helix_angle_deg: 79.59904110059142     # helix angle alpha, deg
  coils: 1                               # number of coils n
  length_mm: 305.9170162305236           # arc length L of the helix rod, mm
  diameter_mm: 4                         # rod diameter, mm
shell:
  outer_diameter_mm: 39.5264281751588    # shell outer diameter D, mm
  length_mm: 14                          # shell length along the body, mm
  wall_mm: 2.5                           # shell wall thickness, mm
  pin_diameter_mm: 3                     # link pin diameter, mm
  clearance_mm: 0.3                      # print clearance, mm
anchor:
  slope_holes_deg: [0, 7.5, 15, 22.5, 30] # slope angles of the mounting holes, deg
  slope_deg: 5.075372476130724           # slope theta of the hole in use, deg
  foot_width_mm: 0                       # foot plate width (0 = no feet), mm
  foot_thickness_mm: 5                   # foot plate thickness, mm
  foot_below_axis_mm: 25                 # foot lower edge below the body axis, mm
motor:
  speed_rps: 2.9627040430903433          # motor speed, rev/s
  stall_torque_Nm: 0                     # stall torque (0 = no torque line), N m
  no_load_rps: 0                         # no-load speed (0 = no torque line), rev/s
mass_g: 205.40323494933546               # mass of the whole robot, g
# derived (computed from the values above; comments, not read back):
#   amplitude_mm: 8.78995
#   axial_length_mm: 300.89
#   wavelength_mm: 300.89
#   wave_speed_bound_mm_s: 162.985
#   backbone_length_mm: 303.409
#   helix_diameter_mm: 17.5799
#   inner_diameter_mm: 34.5264
#   helix_envelope_mm: 21.5799
#   min_bend_radius_mm: 260.898
#   shell_count: 22
#   slope_in_hole_set: false
