# The four processes of the distributed run on this host (docs/launch.md):
#   exo-launch launch/local.yaml [--set scenario=scenarios/noise.yaml] [--set domain_id=7]
#                                [--set mode=lockstep] [--set device=left-leg]
#                                [--set run_folder=runs/my-run] [--set security=/abs/keys]
#                                [--set live=127.0.0.1:8765]
# The run ends when the monitor (the terminal process) has written its summary and exited; the
# others are then stopped with SIGINT. ${build_dir} is the folder of exo-launch, where the build
# puts exo-plant & co (override: --set build_dir=...).
name: local
variables:
  scenario: ${launch_dir}/../scenarios/nominal.yaml
  domain_id: 0
  mode: realtime
  device: exo      # the device name: every process (and the e-stop) joins only this device's endpoints
  run_folder: ""   # "" = runs/<scenario>-<mode>-<date-time>
  security: ""     # a keystore (exo-security create): DDS Security on every process; "" = off
  live: ""         # ADDRESS:PORT: the monitor serves the live view there (Foxglove, dashboard); "" = off
security: ${security}
live: ${live}
processes:
  - name: plant
    command: ${build_dir}/exo-plant
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--device", "${device}"]
  - name: observer
    command: ${build_dir}/exo-observer
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--device", "${device}"]
  - name: controller
    command: ${build_dir}/exo-controller
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--device", "${device}"]
  - name: monitor
    command: ${build_dir}/exo-monitor
    args: ["${scenario}", "--domain", "${domain_id}", "--mode", "${mode}", "--device", "${device}", "--output", "${run_folder}"]
    role: terminal
# The operator's e-stop: "e" (or "estop") + Enter at the launcher's terminal runs
# exo-estop engage on this run's domain and device, "r" (or "reset") runs exo-estop reset (docs/safety.md).
estop:
  name: estop
  command: ${build_dir}/exo-estop
  args: ["--domain", "${domain_id}", "--device", "${device}", "--timeout-s", "5"]
shutdown:
  grace_period_s: 5
  terminate_timeout_s: 2
