a: 1
b:
  c: 1
a: 2
