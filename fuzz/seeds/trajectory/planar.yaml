start: [0, 0, 0]
segments:
  - { to: [0.2, 0.1, 0.05], duration: 2, dwell: 0.5 }
  - { to: [0, 0, 0], duration: 2 }
