# expect: processes[0].args: gives --security while the launch file's `security` applies: use one
name: bad
security: /etc/exo/keys
processes:
  - name: plant
    command: /bin/exo-plant
    args: ["--security", "/tmp/other"]
