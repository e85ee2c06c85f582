# expect: variables.list: expected a string, got a list
name: bad
variables:
  list: [1, 2]
processes:
  - name: a
    command: /bin/true
