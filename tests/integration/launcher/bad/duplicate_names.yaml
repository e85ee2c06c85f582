# expect: processes[1].name: 'a' is used by another process
name: bad
processes:
  - name: a
    command: /bin/true
  - name: a
    command: /bin/true
