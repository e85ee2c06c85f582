# expect: name: missing (required)
processes:
  - name: a
    command: /bin/true
