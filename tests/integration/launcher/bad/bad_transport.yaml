# expect: processes[0].transport: expected auto, shm or udp, got 'tcp'
name: bad
processes:
  - name: a
    command: /bin/true
    transport: tcp
