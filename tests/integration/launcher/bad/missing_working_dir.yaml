# expect: processes[0].working_dir: '/nonexistent/dir' is not a directory
name: bad
processes:
  - name: a
    command: /bin/true
    working_dir: /nonexistent/dir
