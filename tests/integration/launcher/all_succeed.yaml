# Three processes that print and exit 0; no terminal role: the run ends when all have exited.
name: all-succeed
processes:
  - name: a
    command: /bin/sh
    args: ["-c", "echo hello from a; printf 'no newline at the end'"]
  - name: bb
    command: sh
    args: ["-c", "echo to stderr >&2; echo to stdout"]
  - name: longer_name_12
    command: /bin/sh
    args: ["-c", "sleep 0.2; echo 'first\r\nsecond'"]
shutdown:
  grace_period_s: 2
