# ${...} in args, env and working_dir; --set target=exo replaces 'world'.
name: substitution
variables:
  greeting: hello
  target: world
  combined: "${greeting}, ${target}"
processes:
  - name: echo
    command: /bin/sh
    args:
      - "-c"
      - >-
        echo "combined=${combined}";
        echo "env=$GREETING";
        echo "launch_dir=${launch_dir}";
        echo "cwd=$(pwd)";
        echo "home=${env:HOME}";
        echo "fallback=${env:EXO_SURELY_UNSET_VARIABLE:-fallback-value}";
        echo 'literal=$${not_a_variable}';
        echo "shell_pid=$$" | sed 's/[0-9][0-9]*$/N/'
    env:
      GREETING: "${greeting}!"
    working_dir: "${launch_dir}"
