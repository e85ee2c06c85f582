# Creates Fast DDS-like files in /dev/shm: the run's unused ones must be removed at the end.
name: shm
variables:
  marker: unset
  go_file: /nonexistent  # the test creates it once it holds the '_busy' file open
processes:
  - name: shm_user
    command: /bin/sh
    args:
      - "-c"
      - >-
        : > /dev/shm/fastrtps_exotest_${marker}_stale;
        : > /dev/shm/fast_datasharing_exotest_${marker}_stale;
        : > /dev/shm/sem.fastrtps_exotest_${marker}_stale;
        : > /dev/shm/exotest_${marker}_other;
        : > /dev/shm/fastrtps_exotest_${marker}_busy;
        echo ready;
        i=0; while [ ! -e ${go_file} ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i+1)); done
