# Written for a check of new robots from their core fields (FIDELITY.md, "Layouts written for the occasion"); never tuned on.
name: offset8
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 40.0
  center_of_mass: [0.02, -0.01, -0.05]
  inertia: [1.5, 1.2, 1.8]
cables:
  - { frame: [0.0, 0.0, 4.0], platform: [-0.3, -0.2, 0.2] }
  - { frame: [7.0, 0.0, 4.0], platform: [0.3, -0.2, 0.2] }
  - { frame: [7.0, 5.0, 4.0], platform: [0.3, 0.2, 0.2] }
  - { frame: [0.0, 5.0, 4.0], platform: [-0.3, 0.2, 0.2] }
  - { frame: [0.0, 0.0, 0.5], platform: [-0.3, 0.2, -0.2] }
  - { frame: [7.0, 0.0, 0.5], platform: [0.3, 0.2, -0.2] }
  - { frame: [7.0, 5.0, 0.5], platform: [0.3, -0.2, -0.2] }
  - { frame: [0.0, 5.0, 0.5], platform: [-0.3, -0.2, -0.2] }
tension: { min: 50.0, max: 1500.0 }
home: [3.0, 2.0, 2.0, 0, 0, 0]
