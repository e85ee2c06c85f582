# A 10 s nominal run for the distributed pause test: the step load (3, 2) N·m at 7 s as in the
# shipped nominal; everything else its defaults.
name: nominal-10s
description: "nominal, shortened to 10 s (distributed integration tests)."
duration_s: 10.0

plant:
  step_load:
    enabled: true

metrics:
  windows:
    - {name: all, start_s: 0.0, end_s: 10.0}
    - {name: settled, start_s: 2.0, end_s: 10.0}
