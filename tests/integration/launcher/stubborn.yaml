# A worker ignoring SIGINT, for "a second Ctrl-C skips the grace period".
name: stubborn
variables:
  marker: unset
processes:
  - name: stubborn
    command: /bin/sh
    args: ["-c", "trap '' INT; trap 'echo got-TERM; exit 0' TERM; echo ready; while :; do sleep 0.1; done", "${marker}"]
shutdown:
  grace_period_s: 10
