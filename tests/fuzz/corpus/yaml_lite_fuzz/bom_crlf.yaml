fx: 1
T_BS:
  data: [1, 2]
