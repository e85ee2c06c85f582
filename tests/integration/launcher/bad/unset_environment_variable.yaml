# expect: processes[0].env.X: environment variable 'EXO_SURELY_UNSET_VARIABLE' is not set
name: bad
processes:
  - name: a
    command: /bin/true
    env:
      X: "${env:EXO_SURELY_UNSET_VARIABLE}"
