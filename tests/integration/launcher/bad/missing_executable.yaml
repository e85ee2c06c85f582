# expect: processes[0].command: '/nonexistent/exo-plant' does not exist (not built yet, or a wrong ${build_dir}?) (line 5)
name: bad
processes:
  - name: plant
    command: /nonexistent/exo-plant
