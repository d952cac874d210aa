rows:
- {speed_mm_s: -0.0, sd_mm_s: -0.0}
