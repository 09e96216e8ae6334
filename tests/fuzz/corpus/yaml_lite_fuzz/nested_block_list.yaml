%YAML 1.2
---
a:
  b:
    c: 'quoted # not a comment'
  list:
    - 1
    - "two"
  flow: [1, 'a, b',
         3]  # comment
empty:
last: []
...
