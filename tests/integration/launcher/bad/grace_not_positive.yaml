# expect: shutdown.grace_period_s: must be > 0, got 0
name: bad
processes:
  - name: a
    command: /bin/true
shutdown:
  grace_period_s: 0
