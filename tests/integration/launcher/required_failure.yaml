# 'failing' exits 3 after 0.5 s: the workers must be stopped at once (SIGINT), long before the
# grace period; 'late' never starts.
name: required-failure
variables:
  marker: unset
processes:
  - name: trapper
    command: /bin/sh
    args: ["-c", "trap 'echo got-INT; exit 130' INT; echo ready; while :; do sleep 0.1; done", "${marker}"]
  - name: plain
    command: /bin/sh
    args: ["-c", "echo ready; while :; do sleep 0.1; done", "${marker}"]
  - name: failing
    command: /bin/sh
    args: ["-c", "sleep 0.5; echo failing now >&2; exit 3", "${marker}"]
  - name: late
    command: /bin/sh
    args: ["-c", "echo should not run"]
    start_delay_s: 10
shutdown:
  grace_period_s: 3
