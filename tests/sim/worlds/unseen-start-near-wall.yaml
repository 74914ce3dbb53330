version: 1
name: unseen-start-near-wall
# The vehicle starts 1.2 m from a long wall (its circle is 0.8 m), facing along it.
area: {origin: [-20, -25], size: [30, 50], resolution: 0.5}
depth: 1.5
start: {north: -1.2, east: -10, yaw: 90}
camera: left
structures:
  - name: wall
    polygon: [[0, -18], [2, -18], [2, 18], [0, 18]]
