# expect: live: 'localhost' is not an IP address (e.g. 127.0.0.1, 0.0.0.0 for every interface, [::1])
name: bad
live: localhost:8765
processes:
  - name: monitor
    command: /bin/exo-monitor
