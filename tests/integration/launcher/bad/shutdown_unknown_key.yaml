# expect: shutdown.grace: unknown key (expected one of: grace_period_s, terminate_timeout_s, clean_shm)
name: bad
processes:
  - name: a
    command: /bin/true
shutdown:
  grace: 1
