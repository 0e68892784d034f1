// Snapshot of what `dynamics` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// The twist derivative (eq. 1) split as a = M⁻¹W τ + M⁻¹(g − Cẋ): returns
/// (M⁻¹W, M⁻¹(g − Cẋ)) at the pose whose W and R (or sin, cos) `geometry` holds. None when
/// M cannot be factorised.
fn accelerations(
    geometry: &Geometry,
    twist: &[f64; DOF],
) -> Option<([[f64; CABLES]; DOF], [f64; DOF])> {
    let w = &geometry.wrench;
    let _ = (&geometry.sin_cos, twist);

    // M = diag(m_p, m_p, izz), C ẋ = 0 and g = [m_p g⃗; 0] for c = 0.
    let mut per_tension = [[0.0; CABLES]; 3];
    per_tension[0][0] = w[0][0] * 0.2;
    per_tension[1][0] = w[1][0] * 0.2;
    per_tension[2][0] = w[2][0] * 13.333333333333334;
    per_tension[0][1] = w[0][1] * 0.2;
    per_tension[1][1] = w[1][1] * 0.2;
    per_tension[2][1] = w[2][1] * 13.333333333333334;
    per_tension[0][2] = w[0][2] * 0.2;
    per_tension[1][2] = w[1][2] * 0.2;
    per_tension[2][2] = w[2][2] * 13.333333333333334;
    per_tension[0][3] = w[0][3] * 0.2;
    per_tension[1][3] = w[1][3] * 0.2;
    per_tension[2][3] = w[2][3] * 13.333333333333334;
    Some((per_tension, [0.0, -9.81, 0.0]))
}
