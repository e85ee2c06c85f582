# A short nominal run for the distributed tests: 6 s at 1 kHz, the step load (3, 2) N·m at 3 s
# instead of 7 s so that it falls inside the run; everything else the shipped nominal's defaults.
name: nominal-6s
description: "nominal, shortened to 6 s with the step load at 3 s (distributed integration tests)."
duration_s: 6.0

plant:
  step_load:
    enabled: true
    start_s: 3.0

metrics:
  windows:
    - {name: all, start_s: 0.0, end_s: 6.0}
    - {name: settled, start_s: 2.0, end_s: 6.0}
