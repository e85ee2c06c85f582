# expect: processes[0].required: expected true or false, got 'maybe'
name: bad
processes:
  - name: a
    command: /bin/true
    required: maybe
