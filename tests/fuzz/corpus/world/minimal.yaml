version: 1
name: minimal
area: {origin: [0, 0], size: [10, 10], resolution: 1}
depth: 2
start: {north: 1, east: 1, yaw: 0}
camera: left
structures: []
