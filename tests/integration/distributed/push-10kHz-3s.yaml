# A second short 10 kHz lockstep run, unlike nominal-10kHz-4s.yaml: 3 s at 10 kHz (30 000 samples,
# ~3 s of lockstep here) with a (15, 10) N·m step load at 1.5 s, so two devices' runs on one domain
# (two_devices_test.sh) overlap for seconds and differ; everything else the shipped nominal's defaults.
name: push-10kHz-3s
description: "nominal at 10 kHz, 3 s, with a (15, 10) N·m step load at 1.5 s (distributed two-devices test)."
duration_s: 3.0
sample_rate_hz: 10000.0

plant:
  step_load:
    enabled: true
    start_s: 1.5
    torque_Nm: [15, 10]

metrics:
  windows:
    - {name: all, start_s: 0.0, end_s: 3.0}
    - {name: settled, start_s: 1.0, end_s: 3.0}
