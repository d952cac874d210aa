# The paper's robot: Huang, Ming, Yin, "A Novel Sidewinding Snake Robot with
# Non-zero Slope in Granular Terrains Modeled by DRFM", IEEE/ASME T-Mech.
# The same values are embedded in sidewind (sw_design_default); this file
# loads to exactly that design.  Units are in the key names.  Values the
# paper does not give are marked "assumption".
name: huang2023

rod:                          # the helix rod the motor spins
  helix_angle_deg: 60         # paper: helix angle alpha = 60 deg
  coils: 2                    # paper: n = 2 coils
  length_mm: 350              # paper: arc length L = 350 mm
  diameter_mm: 4              # assumption: the paper gives no rod diameter
  hub_diameter_mm: 8          # assumption: coupling hub on the motor shaft (printable parts)
  journal_length_mm: 12       # assumption: tail journal, slides in the tail anchor's bearing

shell:                        # the body shells (rings linked by pins)
  outer_diameter_mm: 40       # paper: D = 40 mm (the printed shell measures 40.4 mm)
  length_mm: 14               # paper: printed shell 14 mm long
  wall_mm: 2.5                # paper: printed shell 35.0 mm inside at D = 40 mm
  pin_diameter_mm: 3          # assumption: the paper gives no pin size
  clearance_mm: 0.3           # assumption: a common FDM print clearance
  side_length_mm: 2           # paper: the printed shell's ring is 2.0 mm long at its sides
  web_mm: 2                   # assumption: web with the rod slot
  lug_wall_mm: 1.5            # assumption: material around the pin holes

anchor:                       # head and tail anchors
  slope_holes_deg: [0, 7.5, 15, 22.5, 30]  # paper: mounting holes at 0, 7.5, 15, 22.5, 30 deg
  slope_deg: 15               # paper: the 15 deg hole of its motor-speed study
  foot_width_mm: 50           # assumption (SPEC §2 default): the paper gives no foot size
  foot_thickness_mm: 5        # assumption (SPEC §2 default)
  foot_below_axis_mm: 25      # assumption (SPEC §2 default): 5 mm below the shells' bottom
  length_mm: 16               # paper: the printed head anchor is 16 mm long

motor:
  speed_rps: 1.5              # paper: motor run at 0.5-3 rev/s; 1.5 is a mid-range choice
  stall_torque_Nm: 0          # assumption: the paper gives no motor line (0 = none)
  no_load_rps: 0              # assumption: as above (0 = none)
  body_diameter_mm: 25        # assumption: a 25 mm gear motor (JGA25-370 class); the paper names none
  shaft_diameter_mm: 4        # assumption: as above
  shaft_flat_mm: 3.5          # assumption: D-flat shaft, 3.5 mm across the flat
  shaft_length_mm: 10         # assumption: shaft beyond the motor face
  boss_diameter_mm: 7         # assumption: bearing boss on the motor face
  coupling: 1                 # assumption: 1 = D-flat socket in the rod's hub, 2 = hex
  screw_diameter_mm: 3        # assumption: M3 face screws
  screw_count: 2              # assumption
  screw_circle_mm: 17         # assumption
  mass_g: 95                  # assumption: for mass auto (sidewind eval --mass auto)

material:
  density_g_per_cm3: 1.24     # assumption: PLA

mass_g: 245                   # paper: robot mass 245 g
