name: bad-indent
anchor:
  slope_deg: 15
 foot_width_mm: 50
