# expect: discovery_server: not with security: the discovery server has no identity
name: bad
security: /etc/exo/keys
discovery_server: {port: 11811}
processes:
  - name: plant
    command: /bin/exo-plant
