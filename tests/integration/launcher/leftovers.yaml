# 'spawner' exits 0 but leaves a background job in its group and an escaped (setsid) process
# that is re-parented to the launcher: both must be stopped at the end of the run.
name: leftovers
variables:
  marker: unset
processes:
  - name: spawner
    command: /bin/sh
    args:
      - "-c"
      - >-
        sh -c 'sleep 30; true' ${marker}-background &
        setsid sh -c 'sleep 30; true' ${marker}-escaped &
        sleep 0.3; echo spawned; exit 0
