# expect: processes[0].env: expected a mapping, got a list
name: bad
processes:
  - name: a
    command: /bin/true
    env: [A=1]
