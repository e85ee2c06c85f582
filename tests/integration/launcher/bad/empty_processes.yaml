# expect: processes: is empty, expected at least one process
name: bad
processes: []
