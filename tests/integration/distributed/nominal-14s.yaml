# A 14 s nominal run for the stalled live-client test: the step load (3, 2) N·m at 7 s as in the
# shipped nominal; everything else its defaults.
name: nominal-14s
description: "nominal, shortened to 14 s (distributed integration tests)."
duration_s: 14.0

plant:
  step_load:
    enabled: true

metrics:
  windows:
    - {name: all, start_s: 0.0, end_s: 14.0}
    - {name: settled, start_s: 2.0, end_s: 14.0}
