# launch/local.yaml's run with SCHED_FIFO for the control processes (as the e-stop tests need on a
# loaded host) and its e-stop command, for estop_keys_test.sh.
name: estop-keys
variables:
  scenario: ${launch_dir}/nominal-10s.yaml
  domain_id: 0
  mode: realtime
  device: exo      # the device name: every process (and the e-stop) joins only this device's endpoints
  run_folder: ""
  fifo_priority: 80
processes:
  - name: plant
    command: ${build_dir}/exo-plant
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--device", "${device}", "--fifo-priority", "${fifo_priority}"]
  - name: observer
    command: ${build_dir}/exo-observer
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--device", "${device}", "--fifo-priority", "${fifo_priority}"]
  - name: controller
    command: ${build_dir}/exo-controller
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--device", "${device}", "--fifo-priority", "${fifo_priority}"]
  - name: monitor
    command: ${build_dir}/exo-monitor
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--device", "${device}", "--output", "${run_folder}"]
    role: terminal
estop:
  name: estop
  command: ${build_dir}/exo-estop
  args: ["--domain", "${domain_id}", "--device", "${device}", "--timeout-s", "5"]
shutdown:
  grace_period_s: 5
  terminate_timeout_s: 2
