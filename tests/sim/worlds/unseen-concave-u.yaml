version: 1
name: unseen-concave-u
# A U-shaped dock with a 6 m wide bay open to the north.
area: {origin: [-12, -12], size: [40, 40], resolution: 0.5}
depth: 1.5
start: {north: -8, east: 7, yaw: 0}
camera: left
structures:
  - name: dock-u
    polygon: [[0, 0], [14, 0], [14, 4], [6, 4], [6, 10], [14, 10], [14, 14], [0, 14]]
