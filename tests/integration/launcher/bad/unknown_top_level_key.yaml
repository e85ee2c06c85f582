# expect: proceses: unknown key
name: bad
proceses: []
