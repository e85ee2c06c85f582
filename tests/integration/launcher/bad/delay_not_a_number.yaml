# expect: processes[0].start_delay_s: expected a finite number, got 'soon'
name: bad
processes:
  - name: a
    command: /bin/true
    start_delay_s: soon
