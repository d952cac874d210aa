design: d.yaml
notes: the same rows as YAML, on the design next to the file
rows:
  - {slope_deg: 0, speed_mm_s: 0, sd_mm_s: 0, trials: 5, stuck: true}
  - {slope_deg: 15, speed_mm_s: 10.2079, sd_mm_s: 1.1256, trials: 5}
  - slope_deg: 22.5
    motor_rps: 2
    rod.coils: 2
    speed_mm_s: 15.7
    sd_mm_s: 1.5
    heading_deg: -3
    heading_sd_deg: 1.5
