# expect: processes[0].name: 'my plant' is not a valid name
name: bad
processes:
  - name: my plant
    command: /bin/true
