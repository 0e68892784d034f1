start: [0, 0]
segments:
  - { to: [1, 0, 0], duration: 0, dwel: 1 }
  - { to: [1e5, 0, 0], duration: 1e12 }
payload:
  - { at: -1, mass: 1e9, ramp: -2 }
