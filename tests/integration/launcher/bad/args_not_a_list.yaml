# expect: processes[0].args: expected a list, got the value 'not a list'
name: bad
processes:
  - name: a
    command: /bin/true
    args: not a list
