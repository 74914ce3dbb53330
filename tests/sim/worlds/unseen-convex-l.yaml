version: 1
name: unseen-convex-l
# An L-shaped pier: five convex corners and one concave corner.
area: {origin: [-15, -15], size: [40, 40], resolution: 0.5}
depth: 1.5
start: {north: -10, east: -8, yaw: 45}
camera: right
structures:
  - name: pier-l
    polygon: [[0, 0], [12, 0], [12, 4], [4, 4], [4, 12], [0, 12]]
