# The run ends when the terminal 'monitor' exits; the workers are then stopped, which is a
# success; 'delayed' never starts.
name: terminal
variables:
  marker: unset
processes:
  - name: worker
    command: /bin/sh
    args: ["-c", "trap 'echo worker stopping; exit 0' INT; echo ready; while :; do sleep 0.1; done", "${marker}"]
  - name: plain
    command: /bin/sh
    args: ["-c", "while :; do sleep 0.1; done", "${marker}"]
  - name: monitor
    command: /bin/sh
    args: ["-c", "sleep 0.5; echo monitor summary"]
    role: terminal
  - name: delayed
    command: /bin/sh
    args: ["-c", "echo should not run"]
    start_delay_s: 10
