# CAROCA (IRT Jules Verne and LIRMM), its small 30 kg platform: 8 cables
# from the top of a 3.3 m x 6.3 m x 3.2 m frame, attached crosswise to the
# platform's upper and lower corners. Anchors, mass and inertia as in the
# CASPR model library (darwinlau/CASPR, CAROCA); tension.min 20 N where
# the model has 0. Core fields only.
name: caroca
motion: spatial
gravity: [0, 0, -9.81]
platform:
  mass: 30
  center_of_mass: [0, 0, -0.0738]
  inertia: [1.078, 0.82, 1.341]
cables:
  - { frame: [1.659, -2.850, 3.221], platform: [0.16, 0.14, 0.105] }
  - { frame: [1.350, -3.159, 3.221], platform: [-0.13, -0.21, -0.105] }
  - { frame: [-1.350, -3.159, 3.221], platform: [0.13, -0.21, 0.105] }
  - { frame: [-1.659, -2.850, 3.221], platform: [-0.16, 0.14, -0.105] }
  - { frame: [-1.659, 2.850, 3.221], platform: [-0.16, -0.14, 0.105] }
  - { frame: [-1.350, 3.159, 3.221], platform: [0.13, 0.21, -0.105] }
  - { frame: [1.359, 3.159, 3.221], platform: [-0.13, 0.21, 0.105] }
  - { frame: [1.659, 2.850, 3.221], platform: [0.16, -0.14, -0.105] }
tension: { min: 20, max: 1000 }
home: [0, 0, 1.0, 0, 0, 0]
