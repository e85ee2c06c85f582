# The four processes on three hosts (docs/launch.md, "Remote hosts"): the plant where exo-launch
# runs, the observer and the controller on host b, the monitor on host c. multihost_test.sh fills
# the variables for its network namespaces; on real machines, edit them or pass --set.
name: three-hosts
variables:
  scenario: ${launch_dir}/../../../scenarios/nominal.yaml
  domain_id: 0
  mode: lockstep
  fifo_priority: 0   # SCHED_FIFO of the plant, the observer and the controller (0: normal scheduling)
  peer_timeout: 30   # seconds each process waits for its peers at start
  run_folder: ""
  address_b: 192.168.1.11
  address_c: 192.168.1.12
  user: exo
  identity_file: ${env:HOME}/.ssh/id_ed25519
  known_hosts_file: ${env:HOME}/.ssh/known_hosts
  work_dir: /tmp
  bin_dir: /opt/exo/bin
  bin_dir_c: ${bin_dir}
  security: ""       # the keystore here (exo-security create): DDS Security on every process; "" = off
  security_b: ""     # on b: an exo-security export of its roles ("" = the keystore above)
  security_c: ""
security: ${security}
hosts:
  - name: b
    address: ${address_b}
    user: ${user}
    identity_file: ${identity_file}
    known_hosts_file: ${known_hosts_file}
    working_dir: ${work_dir}
    bin_dir: ${bin_dir}
    env: {EXO_HOST_NAME: b}
    security: ${security_b}
  - name: c
    address: ${address_c}
    user: ${user}
    port: 22
    identity_file: ${identity_file}
    known_hosts_file: ${known_hosts_file}
    working_dir: ${work_dir}
    bin_dir: ${bin_dir_c}
    security: ${security_c}
processes:
  - name: plant
    command: ${build_dir}/exo-plant
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--fifo-priority", "${fifo_priority}", "--peer-timeout", "${peer_timeout}"]
  - name: observer
    host: b
    command: exo-observer
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--fifo-priority", "${fifo_priority}", "--peer-timeout", "${peer_timeout}"]
  - name: controller
    host: b
    command: exo-controller
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--fifo-priority", "${fifo_priority}", "--peer-timeout", "${peer_timeout}"]
  - name: monitor
    host: c
    command: exo-monitor
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--output", "${run_folder}", "--peer-timeout", "${peer_timeout}"]
    role: terminal
shutdown:
  grace_period_s: 5
  terminate_timeout_s: 2
