# kntu_planar.yaml turned into a vertical plane (gravity along -y), cables
# crossed to the platform corner above or below their own so that they hold
# its rotation against the 49 N weight, and limits raised to 5-150 N.
# Core fields only.
name: kntu_vertical
motion: planar
gravity: [0, -9.81]
platform:
  mass: 5
  inertia: 0.1
cables:
  - { frame: [-1.12, -1.05], platform: [-0.15, 0.05] }
  - { frame: [-1.12, 1.05], platform: [-0.15, -0.05] }
  - { frame: [1.12, -1.05], platform: [0.15, 0.05] }
  - { frame: [1.12, 1.05], platform: [0.15, -0.05] }
tension: { min: 5, max: 150 }
home: [0, 0, 0]
