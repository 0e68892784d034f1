# Written for a check of new robots from their core fields (FIDELITY.md, "Layouts written for the occasion"); never tuned on.
name: light8
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 5.0
  center_of_mass: [0, 0, 0.05]
  inertia: [0.2, 0.2, 0.3]
cables:
  - { frame: [-3, -2, 3], platform: [-0.25, -0.25, 0.25] }
  - { frame: [3, -2, 3], platform: [0.25, -0.25, 0.25] }
  - { frame: [3, 2, 3], platform: [0.25, 0.25, 0.25] }
  - { frame: [-3, 2, 3], platform: [-0.25, 0.25, 0.25] }
  - { frame: [-3, -2, 0], platform: [-0.25, 0.25, -0.25] }
  - { frame: [3, -2, 0], platform: [0.25, 0.25, -0.25] }
  - { frame: [3, 2, 0], platform: [0.25, -0.25, -0.25] }
  - { frame: [-3, 2, 0], platform: [-0.25, -0.25, -0.25] }
tension: { min: 10.0, max: 300.0 }
home: [0, 0, 1.5, 0, 0, 0]
