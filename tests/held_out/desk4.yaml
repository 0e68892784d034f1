# Written for a check of new robots from their core fields (FIDELITY.md, "Layouts written for the occasion"); never tuned on.
name: desk4
motion: planar
gravity: [0, -9.81]
platform:
  mass: 2.0
  center_of_mass: [0, 0]
  inertia: 0.02
cables:
  - { frame: [-0.75, -0.5], platform: [0.15, -0.1] }
  - { frame: [0.75, -0.5], platform: [-0.15, -0.1] }
  - { frame: [0.75, 0.5], platform: [0.15, 0.1] }
  - { frame: [-0.75, 0.5], platform: [-0.15, 0.1] }
tension: { min: 5.0, max: 120.0 }
home: [0, 0, 0]
