# expect: processes[0].host: 'robot-pc': remote hosts are not supported yet (issue: remote launch)
name: bad
processes:
  - name: plant
    command: /bin/true
    host: robot-pc
