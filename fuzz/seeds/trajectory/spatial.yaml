start: [0, 0, 1.2, 0, 0, 0]
segments:
  - to: [0.5, 0.2, 1.5, 0, 0, 0.1]
    duration: 4.0
    dwell: 1.0
  - { to: [0, 0, 1.2, 0, 0, 0], duration: 3 }
payload:
  - at: 6.0
    mass: 11.5
    ramp: 0.2
