# A short nominal run for the capture test: 3 s at 1 kHz, the step load (3, 2) N·m at 1.5 s so
# that it falls inside the run; everything else the shipped nominal's defaults.
name: nominal-3s
description: "nominal, shortened to 3 s with the step load at 1.5 s (security capture test)."
duration_s: 3.0

plant:
  step_load:
    enabled: true
    start_s: 1.5

metrics:
  windows:
    - {name: all, start_s: 0.0, end_s: 3.0}
    - {name: settled, start_s: 2.0, end_s: 3.0}
