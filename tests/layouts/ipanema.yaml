# IPAnema (Fraunhofer IPA), the crossed layout of the CASPR model library
# (darwinlau/CASPR, IPAnema_1, cable set IROS_CASPR_2016): 8 cables, four
# from 5 m up and four from 1 m up, 25 kg. tension.min 10 N where the model
# has 0, and 720 N on every cable. Core fields only.
name: ipanema
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 25.0
  inertia: [14.0, 14.0, 14.0]
cables:
  - { frame: [-2.0, 3.0, 5.0], platform: [0.65, 0.125, 0.25] }
  - { frame: [4.0, 3.0, 5.0], platform: [-0.65, 0.125, 0.25] }
  - { frame: [4.0, -1.5, 5.0], platform: [0.65, -0.125, 0.25] }
  - { frame: [-4.0, -3.0, 5.0], platform: [-0.65, -0.125, 0.25] }
  - { frame: [-4.0, 3.0, 1.0], platform: [-0.75, 0.10, 0.75] }
  - { frame: [4.0, 3.0, 1.0], platform: [0.75, 0.10, 0.75] }
  - { frame: [4.0, -3.0, 1.0], platform: [0.75, -0.10, 0.75] }
  - { frame: [-4.0, -3.0, 1.0], platform: [-0.75, -0.10, 0.75] }
tension: { min: 10, max: 720 }
home: [0, 0, 1.0, 0, 0, 0]
