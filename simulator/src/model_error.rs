//! How far the plant is from the description the controller was generated
//! from: the errors a calibrated robot keeps.
//!
//! A controller is generated from a description whose numbers were
//! measured: the drawing points by a laser tracker or a self-calibration,
//! the mass and inertia from CAD or identification, EA from a tensile test
//! of a sample. The real robot differs from each by the measurement's
//! residual. [`ModelError::typical`] draws such a robot: every error has a
//! magnitude (what the literature reports for a calibrated CDPR, FIDELITY.md
//! gives the sources) and a direction or sign drawn from a seed, so that a
//! run reproduces and another seed gives another robot of the same class:
//!
//! ```text
//! m_plant   = m (1 + δ_m s_m)                 s ∈ {−1, +1} drawn
//! I_plant   = I (1 + δ_I s_I)
//! c_plant   = c + δ_c e_c                     e a unit vector drawn
//! A_i,plant = A_i + δ_A e_i                   (each drawing point)
//! B_i,plant = B_i + δ_B e'_i                  (each attachment point)
//! r_plant   = r (1 + δ_r s_r)                 (the drums' radius: length per motor radian)
//! EA_plant  = EA (1 + δ_EA s_EA)
//! ```
//!
//! and the pose the encoders are zeroed at is not exactly home: the plant
//! rests at home + δ_h e_h while the controller's calibration assumes home
//! (the homing error, which no controller without external sensing can
//! see: it is in every figure of the true pose). Planar robots keep their
//! points and the homing error in their plane.

use crate::plant::{Hardware, PlantParams};
use cdpr_reference::robot::{Motion, Robot};
use nalgebra::Vector3;

/// The plant a run is tried on, beside the controller's description.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantSetup {
    /// The plant's own robot.
    pub robot: Robot,
    /// Its physical parameters.
    pub params: PlantParams,
    /// What differs from the description, in words.
    pub drawn: String,
}

/// The realistic plant of `robot`: `params` (the description's plant, its EA
/// as identified on the robot in motion) with `hardware`'s effects and the
/// robot drawn with `error`. The plant's long-term EA is the identified one
/// times the drawn error over [`Hardware::identified_stiffness_factor`];
/// the integration step is left to the caller to check
/// ([`crate::integration::with_integration_step`]): the cables are stiffer
/// against fast changes.
pub fn realistic_plant(
    robot: &Robot,
    params: &PlantParams,
    hardware: Hardware,
    error: &ModelError,
) -> PlantSetup {
    let drawn = error.apply(robot);
    let params = PlantParams {
        cable_stiffness: params.cable_stiffness * drawn.cable_stiffness_factor
            / hardware.identified_stiffness_factor(),
        hardware,
        ..params.clone()
    };
    PlantSetup {
        robot: drawn.robot,
        params,
        drawn: drawn.drawn,
    }
}

/// The magnitudes of the plant's differences from the description.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError {
    /// |δ_m|: relative mass error.
    pub mass: f64,
    /// |δ_I|: relative inertia error.
    pub inertia: f64,
    /// |δ_c|: centre-of-mass offset, m.
    pub center_of_mass: f64,
    /// |δ_A|: each drawing point's offset, m.
    pub frame_points: f64,
    /// |δ_B|: each attachment point's offset, m.
    pub platform_points: f64,
    /// |δ_r|: relative error of the drums' radius.
    pub drum_radius: f64,
    /// |δ_EA|: relative error of the cables' stiffness.
    pub cable_stiffness: f64,
    /// |δ_h|: the homing error (the true pose at calibration), m.
    pub home: f64,
    /// Seed of the directions and signs.
    pub seed: u64,
}

/// One drawn plant: the description the plant is built from and its EA factor.
#[derive(Clone, Debug, PartialEq)]
pub struct PerturbedPlant {
    /// The plant's robot (geometry, mass, inertia, drums, home).
    pub robot: Robot,
    /// EA_plant / EA.
    pub cable_stiffness_factor: f64,
    /// What was drawn, in words, for the summary beside the results.
    pub drawn: String,
}

impl ModelError {
    /// No error: the plant is the description.
    pub const NONE: ModelError = ModelError {
        mass: 0.0,
        inertia: 0.0,
        center_of_mass: 0.0,
        frame_points: 0.0,
        platform_points: 0.0,
        drum_radius: 0.0,
        cable_stiffness: 0.0,
        home: 0.0,
        seed: 1,
    };

    /// A calibrated robot (FIDELITY.md gives where each number comes from):
    /// mass 3 %, inertia 10 %, centre of mass 5 mm, drawing points 3 mm,
    /// attachment points 1 mm, drums 0.3 %, EA 25 %, homing 1 mm.
    pub fn typical() -> ModelError {
        ModelError {
            mass: 0.03,
            inertia: 0.10,
            center_of_mass: 0.005,
            frame_points: 0.003,
            platform_points: 0.001,
            drum_radius: 0.003,
            cable_stiffness: 0.25,
            home: 0.001,
            seed: 7,
        }
    }

    /// Whether the plant is the description.
    pub fn is_none(&self) -> bool {
        [
            self.mass,
            self.inertia,
            self.center_of_mass,
            self.frame_points,
            self.platform_points,
            self.drum_radius,
            self.cable_stiffness,
            self.home,
        ]
        .iter()
        .all(|v| *v == 0.0)
    }

    /// The plant drawn from `robot` with these magnitudes.
    pub fn apply(&self, robot: &Robot) -> PerturbedPlant {
        let mut draw = Draw::new(self.seed);
        let mut plant = robot.clone();
        let planar = robot.motion == Motion::Planar;
        let direction = |draw: &mut Draw| draw.direction(planar);
        let s_m = draw.sign();
        let s_i = draw.sign();
        let s_r = draw.sign();
        let s_ea = draw.sign();
        plant.mass *= 1.0 + self.mass * s_m;
        plant.inertia *= 1.0 + self.inertia * s_i;
        plant.center_of_mass += self.center_of_mass * direction(&mut draw);
        for cable in plant.cables.iter_mut() {
            cable.frame += self.frame_points * direction(&mut draw);
            cable.platform += self.platform_points * direction(&mut draw);
        }
        plant.drives.drum_radius *= 1.0 + self.drum_radius * s_r;
        let home = self.home * direction(&mut draw);
        let dims = robot.motion.point_dim();
        for k in 0..dims {
            plant.home[k] += home[k];
        }
        let stiffness = 1.0 + self.cable_stiffness * s_ea;
        let pct = |s: f64, v: f64| format!("{:+.1} %", 100.0 * s * v);
        let drawn = if self.is_none() {
            "the plant is the description (no model error)".to_string()
        } else {
            format!(
                "mass {}, inertia {}, centre of mass {:.1} mm off, drawing points {:.1} mm and attachment points {:.1} mm off, drums {}, EA {}, homing {:.1} mm off (seed {})",
                pct(s_m, self.mass),
                pct(s_i, self.inertia),
                1e3 * self.center_of_mass,
                1e3 * self.frame_points,
                1e3 * self.platform_points,
                pct(s_r, self.drum_radius),
                pct(s_ea, self.cable_stiffness),
                1e3 * self.home,
                self.seed
            )
        };
        PerturbedPlant {
            robot: plant,
            cable_stiffness_factor: stiffness,
            drawn,
        }
    }
}

/// Deterministic draws (xorshift64*), so a run reproduces without a random-number crate.
struct Draw(u64);

impl Draw {
    fn new(seed: u64) -> Draw {
        Draw(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        (bits as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn sign(&mut self) -> f64 {
        if self.uniform() < 0.5 {
            -1.0
        } else {
            1.0
        }
    }

    /// A unit vector, uniform on the sphere (on the circle of the xy plane when planar).
    fn direction(&mut self, planar: bool) -> Vector3<f64> {
        let phi = 2.0 * std::f64::consts::PI * self.uniform();
        if planar {
            return Vector3::new(phi.cos(), phi.sin(), 0.0);
        }
        let z = 2.0 * self.uniform() - 1.0;
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cdpr_reference::examples::planar_robot;

    fn hrpcable() -> Robot {
        cdpr_description::check_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../robots/hrpcable.yaml"
        ))
        .unwrap()
        .robot
    }

    #[test]
    fn the_drawn_errors_have_the_stated_sizes() {
        let robot = hrpcable();
        let e = ModelError::typical();
        let p = e.apply(&robot);
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!((rel(p.robot.mass, robot.mass) - e.mass).abs() < 1e-12);
        assert!((rel(p.robot.inertia[(0, 0)], robot.inertia[(0, 0)]) - e.inertia).abs() < 1e-12);
        assert!(((p.cable_stiffness_factor - 1.0).abs() - e.cable_stiffness).abs() < 1e-12);
        for (a, b) in p.robot.cables.iter().zip(&robot.cables) {
            assert!(((a.frame - b.frame).norm() - e.frame_points).abs() < 1e-12);
            assert!(((a.platform - b.platform).norm() - e.platform_points).abs() < 1e-12);
        }
        let home = (p.robot.home.rows(0, 3) - robot.home.rows(0, 3)).norm();
        assert!((home - e.home).abs() < 1e-12);
        // Reproducible, and another seed is another robot.
        assert_eq!(e.apply(&robot), p);
        let other = ModelError { seed: 8, ..e }.apply(&robot);
        assert_ne!(other.robot.cables[0].frame, p.robot.cables[0].frame);
        assert!(p.drawn.contains("EA"));
    }

    #[test]
    fn planar_robots_stay_in_their_plane_and_none_changes_nothing() {
        let robot = planar_robot();
        let p = ModelError::typical().apply(&robot);
        for (a, b) in p.robot.cables.iter().zip(&robot.cables) {
            assert_eq!(a.frame[2], b.frame[2]);
            assert_eq!(a.platform[2], b.platform[2]);
        }
        assert_eq!(
            p.robot.home[2], robot.home[2],
            "the orientation is not moved"
        );
        let same = ModelError::NONE.apply(&robot);
        assert_eq!(same.robot, robot);
        assert_eq!(same.cable_stiffness_factor, 1.0);
    }
}
