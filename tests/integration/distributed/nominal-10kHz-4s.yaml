# A short 10 kHz lockstep run for the distributed tests: 4 s at 10 kHz (40 000 samples, ~3 s of
# lockstep here), the step load (3, 2) N·m at 2 s; everything else the shipped nominal's defaults.
name: nominal-10kHz-4s
description: "nominal at 10 kHz, shortened to 4 s with the step load at 2 s (distributed integration tests)."
duration_s: 4.0
sample_rate_hz: 10000.0

plant:
  step_load:
    enabled: true
    start_s: 2.0

metrics:
  windows:
    - {name: all, start_s: 0.0, end_s: 4.0}
    - {name: settled, start_s: 1.0, end_s: 4.0}
