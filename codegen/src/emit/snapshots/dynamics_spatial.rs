// Snapshot of what `dynamics` emits for snapshots/spatial.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// The twist derivative (eq. 1) split as a = M⁻¹W τ + M⁻¹(g − Cẋ): returns
/// (M⁻¹W, M⁻¹(g − Cẋ)) at the pose whose W and R (or sin, cos) `geometry` holds. None when
/// M cannot be factorised.
fn accelerations(
    geometry: &Geometry,
    twist: &[f64; DOF],
) -> Option<([[f64; CABLES]; DOF], [f64; DOF])> {
    let w = &geometry.wrench;
    let r = geometry.rotation;
    let m = 15.0;
    let c: [f64; 3] = [-0.05 * r[0][2], -0.05 * r[1][2], -0.05 * r[2][2]];
    let ic: [[f64; 3]; 3] = [
        [
            0.5 * r[0][0] * r[0][0] + 0.5 * r[0][1] * r[0][1] + 0.6 * r[0][2] * r[0][2],
            0.5 * r[0][0] * r[1][0] + 0.5 * r[0][1] * r[1][1] + 0.6 * r[0][2] * r[1][2],
            0.5 * r[0][0] * r[2][0] + 0.5 * r[0][1] * r[2][1] + 0.6 * r[0][2] * r[2][2],
        ],
        [
            0.5 * r[1][0] * r[0][0] + 0.5 * r[1][1] * r[0][1] + 0.6 * r[1][2] * r[0][2],
            0.5 * r[1][0] * r[1][0] + 0.5 * r[1][1] * r[1][1] + 0.6 * r[1][2] * r[1][2],
            0.5 * r[1][0] * r[2][0] + 0.5 * r[1][1] * r[2][1] + 0.6 * r[1][2] * r[2][2],
        ],
        [
            0.5 * r[2][0] * r[0][0] + 0.5 * r[2][1] * r[0][1] + 0.6 * r[2][2] * r[0][2],
            0.5 * r[2][0] * r[1][0] + 0.5 * r[2][1] * r[1][1] + 0.6 * r[2][2] * r[1][2],
            0.5 * r[2][0] * r[2][0] + 0.5 * r[2][1] * r[2][1] + 0.6 * r[2][2] * r[2][2],
        ],
    ];

    // H = I_c + m_p ĉ ĉᵀ = I_c + m_p (|c|² I − c cᵀ).
    let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let h = [
        [
            ic[0][0] + m * (cc - c[0] * c[0]),
            ic[0][1] - m * c[0] * c[1],
            ic[0][2] - m * c[0] * c[2],
        ],
        [
            ic[1][0] - m * c[1] * c[0],
            ic[1][1] + m * (cc - c[1] * c[1]),
            ic[1][2] - m * c[1] * c[2],
        ],
        [
            ic[2][0] - m * c[2] * c[0],
            ic[2][1] - m * c[2] * c[1],
            ic[2][2] + m * (cc - c[2] * c[2]),
        ],
    ];

    // M = [[m_p I, −m_p ĉ], [m_p ĉ, H]] (eq. 2).
    let mass = [
        [m, 0.0, 0.0, 0.0, m * c[2], -m * c[1]],
        [0.0, m, 0.0, -m * c[2], 0.0, m * c[0]],
        [0.0, 0.0, m, m * c[1], -m * c[0], 0.0],
        [0.0, -m * c[2], m * c[1], h[0][0], h[0][1], h[0][2]],
        [m * c[2], 0.0, -m * c[0], h[1][0], h[1][1], h[1][2]],
        [-m * c[1], m * c[0], 0.0, h[2][0], h[2][1], h[2][2]],
    ];
    let omega = [twist[3], twist[4], twist[5]];
    let wc = [
        omega[1] * c[2] - omega[2] * c[1],
        omega[2] * c[0] - omega[0] * c[2],
        omega[0] * c[1] - omega[1] * c[0],
    ];
    let wwc = [
        omega[1] * wc[2] - omega[2] * wc[1],
        omega[2] * wc[0] - omega[0] * wc[2],
        omega[0] * wc[1] - omega[1] * wc[0],
    ];
    let hw = [
        h[0][0] * omega[0] + h[0][1] * omega[1] + h[0][2] * omega[2],
        h[1][0] * omega[0] + h[1][1] * omega[1] + h[1][2] * omega[2],
        h[2][0] * omega[0] + h[2][1] * omega[1] + h[2][2] * omega[2],
    ];
    let whw = [
        omega[1] * hw[2] - omega[2] * hw[1],
        omega[2] * hw[0] - omega[0] * hw[2],
        omega[0] * hw[1] - omega[1] * hw[0],
    ];

    // g = [m_p g⃗; c × m_p g⃗], C ẋ = [m_p ω×(ω×c); ω×Hω].
    let weight = [m * 0.0, m * 0.0, m * (-9.81)];
    let moment = [
        c[1] * weight[2] - c[2] * weight[1],
        c[2] * weight[0] - c[0] * weight[2],
        c[0] * weight[1] - c[1] * weight[0],
    ];
    let free_force = [
        weight[0] - m * wwc[0],
        weight[1] - m * wwc[1],
        weight[2] - m * wwc[2],
        moment[0] - whw[0],
        moment[1] - whw[1],
        moment[2] - whw[2],
    ];
    let mut rhs = [[0.0; DOF]; CABLES + 1];
    rhs[0][0] = w[0][0];
    rhs[0][1] = w[1][0];
    rhs[0][2] = w[2][0];
    rhs[0][3] = w[3][0];
    rhs[0][4] = w[4][0];
    rhs[0][5] = w[5][0];
    rhs[1][0] = w[0][1];
    rhs[1][1] = w[1][1];
    rhs[1][2] = w[2][1];
    rhs[1][3] = w[3][1];
    rhs[1][4] = w[4][1];
    rhs[1][5] = w[5][1];
    rhs[2][0] = w[0][2];
    rhs[2][1] = w[1][2];
    rhs[2][2] = w[2][2];
    rhs[2][3] = w[3][2];
    rhs[2][4] = w[4][2];
    rhs[2][5] = w[5][2];
    rhs[3][0] = w[0][3];
    rhs[3][1] = w[1][3];
    rhs[3][2] = w[2][3];
    rhs[3][3] = w[3][3];
    rhs[3][4] = w[4][3];
    rhs[3][5] = w[5][3];
    rhs[4][0] = w[0][4];
    rhs[4][1] = w[1][4];
    rhs[4][2] = w[2][4];
    rhs[4][3] = w[3][4];
    rhs[4][4] = w[4][4];
    rhs[4][5] = w[5][4];
    rhs[5][0] = w[0][5];
    rhs[5][1] = w[1][5];
    rhs[5][2] = w[2][5];
    rhs[5][3] = w[3][5];
    rhs[5][4] = w[4][5];
    rhs[5][5] = w[5][5];
    rhs[6][0] = w[0][6];
    rhs[6][1] = w[1][6];
    rhs[6][2] = w[2][6];
    rhs[6][3] = w[3][6];
    rhs[6][4] = w[4][6];
    rhs[6][5] = w[5][6];
    rhs[7] = free_force;
    let mut l = [[0.0; 6]; 6];
    let pivot = mass[0][0];
    if !(pivot > 0.0) {
        return None;
    }
    l[0][0] = libm::sqrt(pivot);
    let inv = 1.0 / l[0][0];
    l[1][0] = (mass[1][0]) * inv;
    l[2][0] = (mass[2][0]) * inv;
    l[3][0] = (mass[3][0]) * inv;
    l[4][0] = (mass[4][0]) * inv;
    l[5][0] = (mass[5][0]) * inv;
    let pivot = mass[1][1] - l[1][0] * l[1][0];
    if !(pivot > 0.0) {
        return None;
    }
    l[1][1] = libm::sqrt(pivot);
    let inv = 1.0 / l[1][1];
    l[2][1] = (mass[2][1] - l[2][0] * l[1][0]) * inv;
    l[3][1] = (mass[3][1] - l[3][0] * l[1][0]) * inv;
    l[4][1] = (mass[4][1] - l[4][0] * l[1][0]) * inv;
    l[5][1] = (mass[5][1] - l[5][0] * l[1][0]) * inv;
    let pivot = mass[2][2] - l[2][0] * l[2][0] - l[2][1] * l[2][1];
    if !(pivot > 0.0) {
        return None;
    }
    l[2][2] = libm::sqrt(pivot);
    let inv = 1.0 / l[2][2];
    l[3][2] = (mass[3][2] - l[3][0] * l[2][0] - l[3][1] * l[2][1]) * inv;
    l[4][2] = (mass[4][2] - l[4][0] * l[2][0] - l[4][1] * l[2][1]) * inv;
    l[5][2] = (mass[5][2] - l[5][0] * l[2][0] - l[5][1] * l[2][1]) * inv;
    let pivot = mass[3][3] - l[3][0] * l[3][0] - l[3][1] * l[3][1] - l[3][2] * l[3][2];
    if !(pivot > 0.0) {
        return None;
    }
    l[3][3] = libm::sqrt(pivot);
    let inv = 1.0 / l[3][3];
    l[4][3] = (mass[4][3] - l[4][0] * l[3][0] - l[4][1] * l[3][1] - l[4][2] * l[3][2])
        * inv;
    l[5][3] = (mass[5][3] - l[5][0] * l[3][0] - l[5][1] * l[3][1] - l[5][2] * l[3][2])
        * inv;
    let pivot = mass[4][4] - l[4][0] * l[4][0] - l[4][1] * l[4][1] - l[4][2] * l[4][2]
        - l[4][3] * l[4][3];
    if !(pivot > 0.0) {
        return None;
    }
    l[4][4] = libm::sqrt(pivot);
    let inv = 1.0 / l[4][4];
    l[5][4] = (mass[5][4] - l[5][0] * l[4][0] - l[5][1] * l[4][1] - l[5][2] * l[4][2]
        - l[5][3] * l[4][3]) * inv;
    let pivot = mass[5][5] - l[5][0] * l[5][0] - l[5][1] * l[5][1] - l[5][2] * l[5][2]
        - l[5][3] * l[5][3] - l[5][4] * l[5][4];
    if !(pivot > 0.0) {
        return None;
    }
    l[5][5] = libm::sqrt(pivot);
    for col in rhs.iter_mut() {
        col[0] = (col[0]) / l[0][0];
        col[1] = (col[1] - l[1][0] * col[0]) / l[1][1];
        col[2] = (col[2] - l[2][0] * col[0] - l[2][1] * col[1]) / l[2][2];
        col[3] = (col[3] - l[3][0] * col[0] - l[3][1] * col[1] - l[3][2] * col[2])
            / l[3][3];
        col[4] = (col[4] - l[4][0] * col[0] - l[4][1] * col[1] - l[4][2] * col[2]
            - l[4][3] * col[3]) / l[4][4];
        col[5] = (col[5] - l[5][0] * col[0] - l[5][1] * col[1] - l[5][2] * col[2]
            - l[5][3] * col[3] - l[5][4] * col[4]) / l[5][5];
        col[5] = (col[5]) / l[5][5];
        col[4] = (col[4] - l[5][4] * col[5]) / l[4][4];
        col[3] = (col[3] - l[4][3] * col[4] - l[5][3] * col[5]) / l[3][3];
        col[2] = (col[2] - l[3][2] * col[3] - l[4][2] * col[4] - l[5][2] * col[5])
            / l[2][2];
        col[1] = (col[1] - l[2][1] * col[2] - l[3][1] * col[3] - l[4][1] * col[4]
            - l[5][1] * col[5]) / l[1][1];
        col[0] = (col[0] - l[1][0] * col[1] - l[2][0] * col[2] - l[3][0] * col[3]
            - l[4][0] * col[4] - l[5][0] * col[5]) / l[0][0];
    }
    let mut per_tension = [[0.0; CABLES]; DOF];
    per_tension[0][0] = rhs[0][0];
    per_tension[1][0] = rhs[0][1];
    per_tension[2][0] = rhs[0][2];
    per_tension[3][0] = rhs[0][3];
    per_tension[4][0] = rhs[0][4];
    per_tension[5][0] = rhs[0][5];
    per_tension[0][1] = rhs[1][0];
    per_tension[1][1] = rhs[1][1];
    per_tension[2][1] = rhs[1][2];
    per_tension[3][1] = rhs[1][3];
    per_tension[4][1] = rhs[1][4];
    per_tension[5][1] = rhs[1][5];
    per_tension[0][2] = rhs[2][0];
    per_tension[1][2] = rhs[2][1];
    per_tension[2][2] = rhs[2][2];
    per_tension[3][2] = rhs[2][3];
    per_tension[4][2] = rhs[2][4];
    per_tension[5][2] = rhs[2][5];
    per_tension[0][3] = rhs[3][0];
    per_tension[1][3] = rhs[3][1];
    per_tension[2][3] = rhs[3][2];
    per_tension[3][3] = rhs[3][3];
    per_tension[4][3] = rhs[3][4];
    per_tension[5][3] = rhs[3][5];
    per_tension[0][4] = rhs[4][0];
    per_tension[1][4] = rhs[4][1];
    per_tension[2][4] = rhs[4][2];
    per_tension[3][4] = rhs[4][3];
    per_tension[4][4] = rhs[4][4];
    per_tension[5][4] = rhs[4][5];
    per_tension[0][5] = rhs[5][0];
    per_tension[1][5] = rhs[5][1];
    per_tension[2][5] = rhs[5][2];
    per_tension[3][5] = rhs[5][3];
    per_tension[4][5] = rhs[5][4];
    per_tension[5][5] = rhs[5][5];
    per_tension[0][6] = rhs[6][0];
    per_tension[1][6] = rhs[6][1];
    per_tension[2][6] = rhs[6][2];
    per_tension[3][6] = rhs[6][3];
    per_tension[4][6] = rhs[6][4];
    per_tension[5][6] = rhs[6][5];
    Some((per_tension, rhs[7]))
}
