# expect: processes[0].args: gives --transport while the launch file's `transport` applies: use one
name: bad
transport: udp
processes:
  - name: plant
    command: /bin/exo-plant
    args: ["--transport", "shm"]
