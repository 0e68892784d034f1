//! Remedies for a loop that [`super::margin_at`] finds unstable or lightly
//! damped: one field of the description changed by a few factors, the
//! first that makes the loop well damped at the failing pose *and at every
//! other pose the analysis holds* reported. Checked at the failing pose
//! alone, a remedy could move the trouble elsewhere: on kntu_planar at
//! Δt = 2 ms, velocity weights at 1 % of the derived ones damped the
//! failing pose (ζ 0.061) and left home unstable (ρ 1.10), and `cdpr check`
//! printed that as a fix.

use super::{margin_at, margins_at, worst, Margin};
use crate::plant::PlantParams;
use cdpr_reference::robot::Robot;
use cdpr_reference::tuning::{state_weights, Knobs};
use nalgebra::DVector;

/// A change of one field that would make an unstable or lightly damped loop sound.
#[derive(Clone, Debug, PartialEq)]
pub struct Remedy {
    /// The description's field.
    pub field: &'static str,
    /// Its new value, as YAML.
    pub value: String,
    /// The least margin with it over every pose the analysis holds
    /// (the worst, as [`worst`] picks it).
    pub margin: Margin,
    /// How many poses it was checked at (the failing one and the others
    /// with a verdict).
    pub poses: usize,
}

fn yaml_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.4e}")).collect();
    format!("[{}]", items.join(", "))
}

/// The one-field changes that make the loop stable and well damped holding
/// `pose` and each of `verdicts` (the poses the loop as described could be
/// linearised at, as [`super::analyse`] returns them), each the smallest
/// of a few factors tried: more velocity weight (damping), less pose
/// weight (a slower MPC), a slower tension loop, a slower disturbance
/// estimate, a heavier tension rate term. The failing pose is tried first,
/// and the others only for a change that makes it sound; a change after
/// which one of them can no longer be linearised is no fix.
pub fn remedies(
    robot: &Robot,
    plant_robot: &Robot,
    params: &PlantParams,
    pose: &DVector<f64>,
    verdicts: &[DVector<f64>],
) -> Vec<Remedy> {
    let others: Vec<DVector<f64>> = verdicts.iter().filter(|p| *p != pose).cloned().collect();
    let mut found = Vec::new();
    for (field, change, factors) in changes() {
        for k in factors {
            let mut r = robot.clone();
            let value = change.apply(&mut r, k);
            let Some(at_pose) = margin_at(&r, plant_robot, params, pose) else {
                continue;
            };
            if !at_pose.well_damped() {
                continue;
            }
            let Some(rest) = margins_at(&r, plant_robot, params, &others)
                .into_iter()
                .collect::<Option<Vec<Margin>>>()
            else {
                continue;
            };
            let mut margins = vec![at_pose];
            margins.extend(rest);
            if margins.iter().all(Margin::well_damped) {
                let poses = margins.len();
                if let Some(least) = worst(&margins).cloned() {
                    found.push(Remedy {
                        field,
                        value,
                        margin: least,
                        poses,
                    });
                }
                break;
            }
        }
    }
    found
}

/// How a remedy changes the robot by a factor k (returning the new value as YAML).
enum Change {
    /// A change of the state weights.
    Weights(fn(&mut Robot, f64) -> String),
    /// A scalar field, multiplied (`true`) or divided by k.
    Scalar(fn(&mut Robot) -> &mut f64, bool),
}

impl Change {
    /// The change by a factor k on `r`; the new value as YAML.
    fn apply(&self, r: &mut Robot, k: f64) -> String {
        match self {
            Change::Weights(apply) => apply(r, k),
            Change::Scalar(field, raise) => {
                let v = field(r);
                if *raise {
                    *v *= k;
                } else {
                    *v /= k;
                }
                format!("{:.4e}", *v)
            }
        }
    }
}

/// The changes tried, each with its field and its factors, mildest first:
/// more velocity weight (damping, from the derived weights when the
/// description's are near zero), more tension weight, less pose weight, a
/// slower tension loop, a slower disturbance estimate, a heavier tension
/// rate term.
fn changes() -> [(&'static str, Change, [f64; 3]); 8] {
    [
        (
            // Velocity weights near zero (the paper's) are not helped by a factor.
            "mpc.weights.state",
            Change::Weights(|r, k| {
                let n = r.dof();
                if let Some(derived) = state_weights(r, &Knobs::default()) {
                    for (w, d) in r.mpc.state_weights[n..].iter_mut().zip(&derived[n..]) {
                        *w = d * k;
                    }
                }
                yaml_list(&r.mpc.state_weights)
            }),
            [0.01, 0.1, 1.0],
        ),
        (
            "mpc.weights.tension",
            Change::Scalar(|r| &mut r.mpc.tension_weight, false),
            [3.0, 10.0, 100.0],
        ),
        (
            "mpc.weights.state",
            Change::Weights(|r, k| {
                let n = r.dof();
                for w in &mut r.mpc.state_weights[n..] {
                    *w = (*w).max(1e-300) * k;
                }
                yaml_list(&r.mpc.state_weights)
            }),
            [10.0, 100.0, 1000.0],
        ),
        (
            "mpc.weights.state",
            Change::Weights(|r, k| {
                let n = r.dof();
                for w in &mut r.mpc.state_weights[..n] {
                    *w /= k;
                }
                yaml_list(&r.mpc.state_weights)
            }),
            [3.0, 10.0, 100.0],
        ),
        (
            "tension_loop.kp",
            Change::Scalar(|r| &mut r.tension_loop.kp, false),
            [2.0, 4.0, 10.0],
        ),
        (
            "tension_loop.ki",
            Change::Scalar(|r| &mut r.tension_loop.ki, false),
            [2.0, 4.0, 10.0],
        ),
        (
            "mpc.disturbance_gain",
            Change::Scalar(|r| &mut r.mpc.disturbance_gain, false),
            [2.0, 4.0, 10.0],
        ),
        (
            "mpc.weights.tension_rate",
            Change::Scalar(|r| &mut r.mpc.tension_rate_weight, true),
            [3.0, 10.0, 100.0],
        ),
    ]
}
