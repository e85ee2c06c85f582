# expect: processes[0].role: expected worker or terminal, got 'boss'
name: bad
processes:
  - name: a
    command: /bin/true
    role: boss
