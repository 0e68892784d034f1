//! First-stage rules that depend on the motion (n, the point dimension):
//! sizes of lists, the cables and their points, the inertia.

use super::*;

/// What depends on the motion: dimensions, home's pitch, the cables (count, directions, coincident points) and a scalar inertia; the cable count when it is usable.
pub(super) fn motion_rules(r: &mut Rules, raw: &RawDescription) -> Option<usize> {
    let motion = raw.motion.as_ref().map(|m| m.value);
    let mut cable_count = None;
    if let Some(motion) = motion {
        let n = motion.dof();
        let dim = motion.point_dim();
        r.length(&raw.gravity, "gravity", dim, motion);
        if raw.center_of_mass.is_some() {
            r.length(&raw.center_of_mass, "platform.center_of_mass", dim, motion);
        }
        if r.length(&raw.home, "home", n, motion) && motion == Motion::Spatial {
            let home = raw.home.as_ref().map(|h| h.value[4]).unwrap_or(0.0);
            if home.abs() > MAX_HOME_PITCH {
                let mark = raw.home.as_ref().map(|h| h.mark).unwrap_or_default();
                r.report.error(
                    mark,
                    format!(
                        "`home` has pitch {} rad, at or near the Euler-angle singularity (±90°)",
                        fmt_num(home)
                    ),
                    "expected |pitch| <= 1.396 rad (80°) at home",
                );
            }
        }
        r.length(&raw.state_weights, "mpc.weights.state", 2 * n, motion);
        if let Some(cables) = &raw.cables {
            let m = cables.value.len();
            if m < n + 1 {
                r.report.error(
                    cables.mark,
                    format!("`cables` has {m} cables, a {} robot needs at least n + 1 = {}", motion.name(), n + 1),
                    "expected redundant actuation: more cables than degrees of freedom, so that every cable can stay taut",
                );
            } else if m > MAX_CABLES {
                r.report.error(
                    cables.mark,
                    format!("`cables` has {m} cables"),
                    format!("expected at most {MAX_CABLES} cables"),
                );
            } else {
                cable_count = Some(m);
            }
            if let Some(direction) = &raw.direction {
                let path = "drives.direction";
                if direction.value.len() != m {
                    r.wrong(
                        direction.mark,
                        path,
                        format!("has {} values for {m} cables", direction.value.len()),
                    );
                }
                for (i, &v) in direction.value.iter().enumerate() {
                    if v != 1.0 && v != -1.0 {
                        r.wrong(direction.mark, path, format!("has {} at [{i}]", fmt_num(v)));
                    }
                }
            }
            for (i, c) in cables.value.iter().enumerate() {
                r.length(&c.frame, &format!("cables[{i}].frame"), dim, motion);
                r.length(&c.platform, &format!("cables[{i}].platform"), dim, motion);
            }
            coincident(
                r,
                cables.value.iter().map(|c| &c.frame),
                "frame",
                "drawing points",
                dim,
            );
            coincident(
                r,
                cables.value.iter().map(|c| &c.platform),
                "platform",
                "attachment points",
                dim,
            );
        }
        if let Some(RawInertia::Scalar(_)) = raw.inertia.as_ref().map(|s| &s.value) {
            if motion == Motion::Spatial {
                let mark = raw.inertia.as_ref().map(|s| s.mark).unwrap_or_default();
                r.wrong(
                    mark,
                    "platform.inertia",
                    "is a single number, a spatial robot needs three axes",
                );
            }
        }
    }
    cable_count
}

/// m·h_c within what the dense Hessian and the solver afford.
pub(super) fn qp_size_rule(r: &mut Rules, raw: &RawDescription, cable_count: Option<usize>) {
    if let (Some(m), Some(hc)) = (cable_count, &raw.control_horizon) {
        let size = m.saturating_mul(hc.value);
        if size > MAX_QP_SIZE {
            r.report.error(
                hc.mark,
                format!("`mpc.control_horizon` ({}) with {m} cables makes a QP of m·h_c = {size} variables", hc.value),
                format!(
                    "expected m·h_c <= {MAX_QP_SIZE}: the dense Hessian and the unrolled solver grow with (m·h_c)², \
                     beyond that neither the control period nor the compile time stays reasonable"
                ),
            );
        }
    }
}

pub(super) fn check_inertia(r: &mut Rules, s: &Spanned<RawInertia>) -> Option<Matrix3<f64>> {
    let m = inertia_matrix(&s.value);
    let path = "platform.inertia";
    for i in 0..3 {
        for j in (i + 1)..3 {
            if (m[(i, j)] - m[(j, i)]).abs() > 1e-12 * m.amax().max(1.0) {
                r.wrong(
                    s.mark,
                    path,
                    format!(
                        "is not symmetric: [{i}][{j}] = {} but [{j}][{i}] = {}",
                        fmt_num(m[(i, j)]),
                        fmt_num(m[(j, i)])
                    ),
                );
                return None;
            }
        }
    }
    let eigenvalues = m.symmetric_eigenvalues();
    let smallest = eigenvalues.min();
    if !(smallest > 0.0) {
        r.wrong(
            s.mark,
            path,
            format!("is not positive definite: smallest eigenvalue {smallest:.6e}"),
        );
        return None;
    }
    if let Some(limit) = limits::of(path) {
        for principal in [smallest, eigenvalues.max()] {
            if let Some(why) = limits::violation(principal, limit) {
                r.wrong(s.mark, path, format!("has a principal moment that {why}"));
                return None;
            }
        }
    }
    Some(m)
}

pub(super) fn coincident<'a>(
    r: &mut Rules,
    points: impl Iterator<Item = &'a Option<Spanned<Vec<f64>>>>,
    field: &str,
    what: &str,
    dim: usize,
) {
    let pts: Vec<(usize, &Spanned<Vec<f64>>)> = points
        .enumerate()
        .filter_map(|(i, p)| p.as_ref().filter(|p| p.value.len() == dim).map(|p| (i, p)))
        .collect();
    for (k, (i, p)) in pts.iter().enumerate() {
        if let Some((j, _)) = pts[..k]
            .iter()
            .find(|(_, q)| (point(&p.value) - point(&q.value)).norm() < MIN_POINT_DISTANCE)
        {
            r.report.error(
                p.mark,
                format!("`cables[{i}].{field}` coincides with `cables[{j}].{field}`"),
                format!("expected distinct {what} (at least {MIN_POINT_DISTANCE:e} m apart)"),
            );
        }
    }
}
