version: 1
name: bad
area: {origin: [0, 0], size: [-10, .inf], resolution: .nan}
depth: 2
start: {north: 100, east: 1, yaw: 0}
camera: up
structures:
  - name: a
    polygon: [[0, 0], [1, 1], [0, 1], [1, 0]]
sonar: {min_range: 5, max_range: 1}
extra_key: 1
