a: [1, 2,
  3
b: 'open
