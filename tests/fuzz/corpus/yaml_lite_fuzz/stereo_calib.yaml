# rectified pair
fx: 718.856
fy: 718.5
cx: 607.1928
cy: 185.2157
baseline: 0.537  # m
x: 1.5
y: -0.25
z: 1.65
roll: 0.01
pitch: -0.02
yaw: 0.03
