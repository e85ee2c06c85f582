# expect: security: 'keys' is not an absolute path (write ${launch_dir}/...)
name: bad
security: keys
processes:
  - name: plant
    command: /bin/exo-plant
