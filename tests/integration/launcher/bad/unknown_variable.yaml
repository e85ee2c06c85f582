# expect: processes[0].args[1]: unknown variable 'scenaro' (defined: launch_dir, build_dir, scenario)
name: bad
variables:
  scenario: nominal.yaml
processes:
  - name: a
    command: /bin/true
    args: ["--scenario", "${scenaro}"]
