# Two looping workers; the test SIGKILLs the launcher and expects them gone (PR_SET_PDEATHSIG).
name: pdeathsig
variables:
  marker: unset
processes:
  - name: one
    command: /bin/sh
    args: ["-c", "echo ready; while :; do sleep 0.1; done", "${marker}"]
  - name: two
    command: /bin/sh
    args: ["-c", "echo ready; while :; do sleep 0.1; done", "${marker}"]
