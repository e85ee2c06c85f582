# expect: processes[0].start_delay_s: must be >= 0, got -1
name: bad
processes:
  - name: a
    command: /bin/true
    start_delay_s: -1
