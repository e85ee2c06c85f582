# expect: processes[1].command: 'exo-no-such-tool' is not found on PATH
name: bad
processes:
  - name: fine
    command: true
  - name: missing
    command: exo-no-such-tool
