# expect: processes[0].args: gives --live while the launch file's `live` applies: use one
name: bad
live: 127.0.0.1:8765
processes:
  - name: monitor
    command: /bin/exo-monitor
    args: ["--live", "0.0.0.0:9000"]
