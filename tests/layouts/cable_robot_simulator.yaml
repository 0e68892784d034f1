# The Cable Robot Simulator (Max Planck Institute for Biological
# Cybernetics): 8 cables in an 11 m x 15 m x 8 m hall, cables of 1 to 14 kN.
# Anchors, limits and the 100 kg platform as in the CASPR model library
# (darwinlau/CASPR, The_Cable_Robot_Simulator). Core fields only.
name: cable_robot_simulator
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 100
  inertia: [10.0, 10.0, 10.0]
cables:
  - { frame: [0.8, 14.9, 7.9], platform: [-1.4, 0.5, -0.7] }
  - { frame: [0.8, 14.9, 0.6], platform: [-0.8, 1.2, 0.7] }
  - { frame: [11.3, 14.6, 7.9], platform: [1.5, 0.4, -0.7] }
  - { frame: [11.3, 14.6, 1.2], platform: [1.0, 1.1, 0.7] }
  - { frame: [11.2, 0.6, 7.9], platform: [0.8, -1.3, -0.7] }
  - { frame: [11.2, 0.5, 1.2], platform: [1.4, -0.6, 0.7] }
  - { frame: [0.42, 0.5, 8.0], platform: [-0.9, -1.2, -0.7] }
  - { frame: [0.42, 0.5, 0.7], platform: [-1.4, -0.4, 0.7] }
tension: { min: 1000, max: 14000 }
home: [5.9, 7.5, 4.3, 0, 0, 0]
