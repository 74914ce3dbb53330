version: 1
name: unseen-small-structures
# Five small structures (1.5 m^2 to 6 m^2) scattered over the box.
area: {origin: [-20, -20], size: [40, 40], resolution: 0.5}
depth: 1.5
start: {north: -16, east: -16, yaw: 45}
camera: right
structures:
  - name: post-a
    polygon: [[-8, -8], [-6.5, -8], [-6.5, -7], [-8, -7]]
  - name: block-b
    polygon: [[-6, 6], [-3, 6], [-3, 8], [-6, 8]]
  - name: block-c
    polygon: [[4, -6], [6, -6], [6, -3], [4, -3]]
  - name: post-d
    polygon: [[8, 8], [9.5, 8], [9.5, 9.5], [8, 9.5]]
  - name: block-e
    polygon: [[0, 0], [2, 0], [2, 2], [0, 2]]
