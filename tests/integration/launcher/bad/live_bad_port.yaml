# expect: live: port '99999' is not a number 0..65535
name: bad
live: 127.0.0.1:99999
processes:
  - name: monitor
    command: /bin/exo-monitor
