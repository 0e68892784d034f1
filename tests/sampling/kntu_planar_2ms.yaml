# The planar robot of K. N. Toosi University (CASPR model library,
# darwinlau/CASPR, KNTU_planar): 5 kg moving in a horizontal plane (no
# gravity in it) on 4 cables of up to 60 N from the corners of a
# 2.24 m x 2.1 m frame. The model attaches two cables to each end of the
# platform at one point; here they are 5 cm apart (distinct points).
# tension.min 1 N. Core fields only.
name: kntu_planar_2ms
motion: planar
gravity: [0, 0]
platform:
  mass: 5
  inertia: 0.1
cables:
  - { frame: [-1.12, -1.05], platform: [-0.15, -0.025] }
  - { frame: [-1.12, 1.05], platform: [-0.15, 0.025] }
  - { frame: [1.12, -1.05], platform: [0.15, -0.025] }
  - { frame: [1.12, 1.05], platform: [0.15, 0.025] }
tension: { min: 1, max: 60 }
home: [0, 0, 0]

# Sampled at 2 ms with everything else derived: each control move is held
# 5 periods (h_p = 30), the derived tuning applied at 10 ms moves
# (reference/src/tuning.rs, "sampling time"); and a 6 ms actuation delay,
# over which the MPC predicts its state, so that the blocked prediction
# starts from the state ahead. The equivalence tests of
# tests/tests/generated.rs run its generated module (tests/build.rs).
mpc:
  dt: 0.002
drives:
  actuation_delay: 0.006
