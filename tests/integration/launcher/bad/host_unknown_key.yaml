# expect: hosts[0].password: unknown key (expected one of: name, address, user, port, identity_file, known_hosts_file, host_key_checking, working_dir, bin_dir, env, security) (line 7)
name: bad
hosts:
  - name: lab-pc
    address: 10.0.0.2
    user: exo
    password: secret
    identity_file: /id
    working_dir: /tmp
    bin_dir: /opt/exo/bin
processes:
  - name: plant
    command: /bin/true
    host: lab-pc
