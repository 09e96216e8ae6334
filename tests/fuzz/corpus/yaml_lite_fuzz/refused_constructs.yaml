a: {b: 1}
c: |
  text
d: &x 1
e: *x
	f: 1
