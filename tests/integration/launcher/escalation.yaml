# 'stubborn' ignores SIGINT and survives SIGTERM: it must get SIGINT, SIGTERM after 1 s and
# SIGKILL after 1 s more, once the terminal process 'short' has ended the run.
name: escalation
variables:
  marker: unset
processes:
  - name: short
    command: /bin/sh
    args: ["-c", "sleep 0.3; echo short done"]
    role: terminal
  - name: stubborn
    command: /bin/sh
    args: ["-c", "trap '' INT; trap 'echo got-TERM' TERM; echo ready; while :; do sleep 0.1; done", "${marker}"]
shutdown:
  grace_period_s: 1
  terminate_timeout_s: 1
