# expect: invalid YAML
name: bad
processes:
  - name: [unclosed
