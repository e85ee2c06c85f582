# expect: processes[0].hots: unknown key (expected one of: name, command, args, env, host, working_dir, start_delay_s, required, role, transport) (line 6)
name: bad
processes:
  - name: a
    command: /bin/true
    hots: local
