# An optional process fails at once; the run goes on, but the exit code still says it failed.
name: optional-failure
processes:
  - name: flaky
    command: /bin/sh
    args: ["-c", "exit 4"]
    required: false
  - name: worker
    command: /bin/sh
    args: ["-c", "sleep 0.5; echo worker finished"]
