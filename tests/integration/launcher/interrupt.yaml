# Three looping workers that report the signal they get (the launcher is interrupted by the test).
name: interrupt
variables:
  marker: unset
processes:
  - name: one
    command: /bin/sh
    args: ["-c", "trap 'echo got-INT; exit 0' INT; trap 'echo got-TERM; exit 0' TERM; echo ready; while :; do sleep 0.1; done", "${marker}"]
  - name: two
    command: /bin/sh
    args: ["-c", "trap 'echo got-INT; exit 0' INT; trap 'echo got-TERM; exit 0' TERM; echo ready; while :; do sleep 0.1; done", "${marker}"]
  - name: three
    command: /bin/sh
    args: ["-c", "trap 'echo got-INT; exit 0' INT; trap 'echo got-TERM; exit 0' TERM; echo ready; while :; do sleep 0.1; done", "${marker}"]
shutdown:
  grace_period_s: 5
