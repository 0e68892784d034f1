//! The wrench-feasible workspace: the poses the cables can hold at rest
//! with every tension inside the limits (the static workspace of CASPR and
//! WireX), computed from the robot's own description, never assumed.
//!
//! A pose x is feasible with margin s when some τ with W(x) τ = −g(x)
//! has τ_min + s ≤ τ_i ≤ τ_max − s ([`holding_margin`], an LP). The
//! experiments ([`crate::scenarios`]) are sized from it: the *reach* of the
//! workspace from home along a pose axis is the largest distance d such
//! that every pose home + t e_k, 0 ≤ t ≤ d, is feasible with the margin
//! [`working_margin`], and a path is scaled down (bisection on its size)
//! until every sample of it is.

use cdpr_reference::distribution::holding_margin;
use cdpr_reference::kinematics::cable_lengths;
use cdpr_reference::robot::{Motion, Robot};
use nalgebra::DVector;

/// The tension margin a sized experiment keeps along its path: 15 % of
/// the tension range, what the accelerations of the motion and the
/// controller's transients need on top of holding the platform; or half
/// the margin at home where home itself has less (a light suspended
/// platform cannot pull its cables far above τ_min), so that the region
/// the experiments move in is never empty.
pub fn working_margin(robot: &Robot) -> f64 {
    let range = 0.15 * (robot.tension_max - robot.tension_min);
    match holding_margin(robot, &robot.home) {
        Some(home) if home > 0.0 => range.min(0.5 * home),
        _ => range,
    }
}

/// Which pose coordinates an experiment moves along.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Axes {
    /// The horizontal pose coordinates, the one of longer reach first (one for planar robots).
    pub horizontal: [Option<usize>; 2],
    /// The coordinate most aligned with gravity.
    pub vertical: usize,
    /// The rotation the experiments turn: yaw (planar: the angle).
    pub rotation: usize,
}

/// The frame's size: the largest distance between two drawing points, m.
pub fn frame_size(robot: &Robot) -> f64 {
    robot
        .cables
        .iter()
        .flat_map(|a| robot.cables.iter().map(move |b| (a.frame - b.frame).norm()))
        .fold(0.0_f64, f64::max)
}

/// Whether `pose` is held with at least `margin` N to spare.
pub fn feasible(robot: &Robot, pose: &DVector<f64>, margin: f64) -> bool {
    holding_margin(robot, pose).is_some_and(|m| m >= margin)
}

/// The reach from `from` along pose coordinate `axis` in direction `sign`
/// (±1) with `margin`, at most `limit` (m or rad), to within `limit` / 1000.
pub fn reach(
    robot: &Robot,
    from: &DVector<f64>,
    axis: usize,
    sign: f64,
    margin: f64,
    limit: f64,
) -> f64 {
    let at = |d: f64| {
        let mut p = from.clone();
        p[axis] += sign * d;
        p
    };
    if !feasible(robot, from, margin) {
        return 0.0;
    }
    // March out in 40 steps (a region need not be convex), then bisect the last one.
    let step = limit / 40.0;
    let mut inside = 0.0;
    while inside < limit {
        let next = (inside + step).min(limit);
        if !feasible(robot, &at(next), margin) {
            let mut outside = next;
            while outside - inside > limit / 1000.0 {
                let mid = 0.5 * (inside + outside);
                if feasible(robot, &at(mid), margin) {
                    inside = mid;
                } else {
                    outside = mid;
                }
            }
            return inside;
        }
        inside = next;
    }
    limit
}

/// The pose coordinates of `robot`'s experiments: vertical is the base
/// axis most aligned with gravity, the horizontal ones are ordered by their
/// reach from home (the shorter of the two directions).
pub fn axes(robot: &Robot) -> Axes {
    let g = robot.gravity;
    let (dims, rotation) = match robot.motion {
        Motion::Spatial => (3, 5),
        Motion::Planar => (2, 2),
    };
    let vertical = (0..dims)
        .max_by(|&a, &b| g[a].abs().total_cmp(&g[b].abs()))
        .unwrap_or(dims - 1);
    let margin = working_margin(robot);
    let size = frame_size(robot);
    let mut horizontal: Vec<(usize, f64)> = (0..dims)
        .filter(|&k| k != vertical)
        .map(|k| {
            let r = reach(robot, &robot.home, k, 1.0, margin, size).min(reach(
                robot,
                &robot.home,
                k,
                -1.0,
                margin,
                size,
            ));
            (k, r)
        })
        .collect();
    horizontal.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    Axes {
        horizontal: [
            horizontal.first().map(|h| h.0),
            horizontal.get(1).map(|h| h.0),
        ],
        vertical,
        rotation,
    }
}

/// The smallest tension margin over `poses` (−∞ where one cannot be held at all).
pub fn path_margin(robot: &Robot, poses: &[DVector<f64>]) -> f64 {
    poses
        .iter()
        .map(|p| holding_margin(robot, p).unwrap_or(f64::NEG_INFINITY))
        .fold(f64::INFINITY, f64::min)
}

/// The largest k in [0, 1] (to 1/256) with every pose of `path(k)` held
/// with `margin`; `path(0)` should be home.
pub fn largest_fraction(
    robot: &Robot,
    margin: f64,
    path: impl Fn(f64) -> Vec<DVector<f64>>,
) -> f64 {
    if path_margin(robot, &path(1.0)) >= margin {
        return 1.0;
    }
    let (mut inside, mut outside) = (0.0, 1.0);
    while outside - inside > 1.0 / 256.0 {
        let mid = 0.5 * (inside + outside);
        if path_margin(robot, &path(mid)) >= margin {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    inside
}

/// The least τ_max (with τ_min kept) that holds every pose of `poses`, to
/// within 0.1 % of the range; None when not even the robot's own τ_max does.
pub fn required_tension_max(robot: &Robot, poses: &[DVector<f64>]) -> Option<f64> {
    let holds = |max: f64| {
        let r = robot.with_tension_limits(robot.tension_min, max);
        path_margin(&r, poses) >= 0.0
    };
    if !holds(robot.tension_max) {
        return None;
    }
    let (mut lo, mut hi) = (robot.tension_min, robot.tension_max);
    while hi - lo > 1e-3 * (robot.tension_max - robot.tension_min) {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// A slice of the workspace through home: the margin at each point of a
/// `resolution` × `resolution` grid over pose coordinates `(i, j)`, each
/// spanning home ± `half_width[k]`.
#[derive(Clone, Debug)]
pub struct Slice {
    /// The two pose coordinates.
    pub axes: (usize, usize),
    /// Grid values of the first coordinate.
    pub u: Vec<f64>,
    /// Grid values of the second coordinate.
    pub v: Vec<f64>,
    /// margin[a][b] at (u[a], v[b]), N (−∞ where no tension holds it).
    pub margin: Vec<Vec<f64>>,
}

/// The slice of coordinates `axes` through home, over the frame's extent
/// (positions) or ±0.5 rad (angles).
pub fn slice(robot: &Robot, axes: (usize, usize), resolution: usize) -> Slice {
    let dims = robot.motion.point_dim();
    let span = |k: usize| -> (f64, f64) {
        if k < dims {
            let values = robot.cables.iter().map(|c| c.frame[k]);
            let lo = values.clone().fold(f64::INFINITY, f64::min);
            let hi = values.fold(f64::NEG_INFINITY, f64::max);
            (lo, hi)
        } else {
            (robot.home[k] - 0.5, robot.home[k] + 0.5)
        }
    };
    let grid = |k: usize| -> Vec<f64> {
        let (lo, hi) = span(k);
        let steps = resolution.max(2) - 1;
        (0..=steps)
            .map(|i| lo + (hi - lo) * i as f64 / steps as f64)
            .collect()
    };
    let (u, v) = (grid(axes.0), grid(axes.1));
    let margin = u
        .iter()
        .map(|&a| {
            v.iter()
                .map(|&b| {
                    let mut p = robot.home.clone();
                    p[axes.0] = a;
                    p[axes.1] = b;
                    // A pose with a cable of zero length is not a pose of the robot.
                    if cable_lengths(robot, &p).iter().any(|&l| l < 1e-6) {
                        return f64::NEG_INFINITY;
                    }
                    holding_margin(robot, &p).unwrap_or(f64::NEG_INFINITY)
                })
                .collect()
        })
        .collect();
    Slice { axes, u, v, margin }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cdpr_reference::examples::planar_robot;

    /// The reach stops where the margin does: just inside is feasible, just beyond is not.
    #[test]
    fn reach_ends_at_the_boundary() {
        let robot = planar_robot();
        let margin = working_margin(&robot);
        let size = frame_size(&robot);
        let r = reach(&robot, &robot.home, 0, 1.0, margin, size);
        assert!(r > 0.0 && r < size, "{r}");
        let mut p = robot.home.clone();
        p[0] += r;
        assert!(feasible(&robot, &p, margin));
        p[0] += size / 500.0;
        assert!(!feasible(&robot, &p, margin));
        let max = required_tension_max(&robot, std::slice::from_ref(&robot.home)).unwrap();
        assert!(max <= robot.tension_max && max > robot.tension_min);
        let held = robot.with_tension_limits(robot.tension_min, max);
        assert!(feasible(&held, &robot.home, 0.0));
    }
}
