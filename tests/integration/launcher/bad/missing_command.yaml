# expect: processes[0].command: missing (required)
name: bad
processes:
  - name: a
