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

shell:                        # the body shells (rings linked by pins)
  outer_diameter_mm: 40       # paper: D = 40 mm (the printed shell measures 40.4 mm)
  length_mm: 14               # paper: printed shell 14 mm long
  wall_mm: 2.5                # paper: printed shell 35.0 mm inside at D = 40 mm
  pin_diameter_mm: 3          # assumption: the paper gives no pin size
  clearance_mm: 0.3           # assumption: a common FDM print clearance

anchor:                       # head and tail anchors
  slope_holes_deg: [0, 7.5, 15, 22.5, 30]  # paper: mounting holes at 0, 7.5, 15, 22.5, 30 deg
  slope_deg: 15               # paper: the 15 deg hole of its motor-speed study
  foot_width_mm: 50           # assumption (SPEC §2 default): the paper gives no foot size
  foot_thickness_mm: 5        # assumption (SPEC §2 default)
  foot_below_axis_mm: 25      # assumption (SPEC §2 default): 5 mm below the shells' bottom

motor:
  speed_rps: 1.5              # paper: motor run at 0.5-3 rev/s; 1.5 is a mid-range choice
  stall_torque_Nm: 0          # assumption: the paper gives no motor line (0 = none)
  no_load_rps: 0              # assumption: as above (0 = none)

mass_g: 245                   # paper: robot mass 245 g
