# expect: variables.build_dir: is a built-in variable (override it with --set instead)
name: bad
variables:
  build_dir: /tmp
processes:
  - name: a
    command: /bin/true
