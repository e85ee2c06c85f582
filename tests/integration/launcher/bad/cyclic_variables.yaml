# expect: variables.a: cyclic variable reference a -> b -> a
name: bad
variables:
  a: "${b}"
  b: "x${a}"
processes:
  - name: a
    command: /bin/true
