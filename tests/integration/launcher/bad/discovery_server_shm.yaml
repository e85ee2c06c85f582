# expect: transport: shm cannot reach the discovery server (it listens on UDP): use auto or udp
name: bad
transport: shm
discovery_server: {port: 11811}
processes:
  - name: plant
    command: /bin/exo-plant
