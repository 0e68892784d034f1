//! Every entry of the prediction the emitter writes is written, at several horizons.

use super::*;
use std::collections::BTreeSet;
use std::path::Path;

/// The index lists `name[i][j]… =` is assigned at in `text` (the
/// tokens' text without spaces), and the pairs `set_symmetric(name, i, j, …)` writes.
fn assigned(text: &str, name: &str) -> BTreeSet<Vec<usize>> {
    let mut out = BTreeSet::new();
    let pattern = format!("{name}[");
    let mut rest = text;
    while let Some(at) = rest.find(&pattern) {
        let preceded_by_name = rest[..at]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '.');
        let mut tail = &rest[at + name.len()..];
        let mut index = Vec::new();
        while let Some(inner) = tail.strip_prefix('[') {
            let Some(close) = inner.find(']') else { break };
            let Ok(i) = inner[..close].parse() else { break };
            index.push(i);
            tail = &inner[close + 1..];
        }
        if !preceded_by_name && tail.starts_with('=') && !tail.starts_with("==") {
            out.insert(index);
        }
        rest = &rest[at + pattern.len()..];
    }
    // `set_symmetric(name, i, j, v)` writes [i][j] and [j][i].
    let call = format!("set_symmetric({name},");
    let mut rest = text;
    while let Some(at) = rest.find(&call) {
        let args: Vec<usize> = rest[at + call.len()..]
            .splitn(3, ',')
            .take(2)
            .filter_map(|a| a.parse().ok())
            .collect();
        if let [i, j] = args[..] {
            out.insert(vec![i, j]);
            out.insert(vec![j, i]);
        }
        rest = &rest[at + call.len()..];
    }
    out
}

fn all(dims: &[usize]) -> BTreeSet<Vec<usize>> {
    dims.iter().fold(BTreeSet::from([vec![]]), |acc, &d| {
        acc.into_iter()
            .flat_map(|v| {
                (0..d).map(move |i| {
                    let mut w = v.clone();
                    w.push(i);
                    w
                })
            })
            .collect()
    })
}

/// The controller keeps its `Prediction` between steps without zeroing
/// it: that is only sound while `mpc_qp` writes every entry, on every
/// robot and every pair of horizons.
#[test]
fn every_entry_of_the_prediction_is_written() {
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    for name in ["planar4", "hrpcable", "spatial7", "gantry8"] {
        let source = std::fs::read_to_string(robots.join(format!("{name}.yaml"))).unwrap();
        // (h_p, h_c, b): the last two with the moves blocked.
        for (hp, hc, blocking) in [
            (None, None, 1),
            (Some(1), Some(1), 1),
            (Some(5), Some(2), 1),
            (Some(9), Some(4), 1),
            (Some(12), Some(3), 2),
            (Some(20), Some(4), 5),
        ] {
            let mut text = source.clone();
            if let (Some(hp), Some(hc)) = (hp, hc) {
                text = text
                    .lines()
                    .map(|l| match l.trim_start() {
                        t if t.starts_with("prediction_horizon:") => {
                            format!("  prediction_horizon: {hp}")
                        }
                        t if t.starts_with("control_horizon:") => {
                            format!("  control_horizon: {hc}\n  move_blocking: {blocking}")
                        }
                        _ => l.to_string(),
                    })
                    .collect::<Vec<_>>()
                    .join("\n");
            }
            let checked = cdpr_description::check_source(name, text.as_bytes())
                .unwrap_or_else(|e| panic!("{name} h_p {hp:?} h_c {hc:?}: {e:?}"));
            let ctx = Ctx::new(&checked.robot, &checked.generator, Default::default());
            let emitted = emit(&ctx).to_string().replace(' ', "");
            let (n, m, q) = (ctx.n, ctx.m, ctx.nq);
            assert_eq!(checked.robot.mpc.move_blocking, blocking, "{name}");
            let what = format!("{name} (h_p {}, h_c {}, b {blocking})", ctx.hp, ctx.hc);
            assert_eq!(assigned(&emitted, "hessian"), all(&[q, q]), "{what}: H_c");
            assert_eq!(assigned(&emitted, "gradient"), all(&[q]), "{what}: d");
            assert_eq!(assigned(&emitted, "b_v"), all(&[n, m]), "{what}: B_v");
            assert_eq!(
                assigned(&emitted, "free_velocity"),
                all(&[n]),
                "{what}: free velocity"
            );
        }
    }
}

use super::functions::identifiers;

/// A weight of zero leaves rows out: what only they read is not written
/// either, so that no binding of the emitted code goes unread (rustc's
/// `unused_variables`, which the module's clippy allowance does not cover),
/// whichever half of K_Y is zero, planar or spatial, with a delay or not.
#[test]
fn zero_weights_leave_no_binding_unread() {
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    for name in ["planar4", "hrpcable", "spatial7"] {
        let source = std::fs::read_to_string(robots.join(format!("{name}.yaml"))).unwrap();
        let start = source.find("state: [").expect("state weights") + "state: [".len();
        let end = start + source[start..].find(']').unwrap();
        let weights: Vec<&str> = source[start..end].split(',').map(str::trim).collect();
        let n = weights.len() / 2;
        for zero in [0..n, n..2 * n] {
            let changed: Vec<&str> = (0..2 * n)
                .map(|i| if zero.contains(&i) { "0" } else { weights[i] })
                .collect();
            let text = format!(
                "{}{}{}",
                &source[..start],
                changed.join(", "),
                &source[end..]
            );
            let checked = cdpr_description::check_source(name, text.as_bytes())
                .unwrap_or_else(|e| panic!("{name} zero {zero:?}: {e:?}"));
            let ctx = Ctx::new(&checked.robot, &checked.generator, Default::default());
            let mut names = Vec::new();
            identifiers(emit(&ctx), &mut names);
            for (k, word) in names.iter().enumerate() {
                if word != "let" {
                    continue;
                }
                let bound = match names.get(k + 1).map(String::as_str) {
                    Some("mut") => &names[k + 2],
                    Some(_) => &names[k + 1],
                    None => continue,
                };
                let reads = names.iter().filter(|w| *w == bound).count();
                assert!(
                    bound.starts_with('_') || reads >= 2,
                    "{name}, weights {zero:?} zero: `{bound}` is bound and never read"
                );
            }
        }
    }
}

/// The integer coefficients the emitter builds E from are the reference's
/// E block for block: E_{k,j} = [α_kj P; β_kj B_v] with B = [P; B_v], for
/// one move per period and with the moves blocked (b = 2, 5; h_p = 6b),
/// on a planar and a spatial robot.
#[test]
fn the_block_coefficients_are_the_references_prediction() {
    use cdpr_reference::discrete::discrete_model;
    use cdpr_reference::prediction::condensed_prediction;
    use nalgebra::DVector;
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    for name in ["planar4", "hrpcable"] {
        let source = std::fs::read_to_string(robots.join(format!("{name}.yaml"))).unwrap();
        let robot = cdpr_description::check_source(name, source.as_bytes())
            .unwrap_or_else(|e| panic!("{name}: {e:?}"))
            .robot;
        let (n, m, hc) = (robot.dof(), robot.cable_count(), robot.mpc.control_horizon);
        let mut state = DVector::zeros(2 * n);
        state.rows_mut(0, n).copy_from(&robot.home);
        let model = discrete_model(&robot, &state).unwrap();
        let (p, b_v) = (
            model.b.rows(0, n).into_owned(),
            model.b.rows(n, n).into_owned(),
        );
        for blocking in [1, 2, 5] {
            let hp = 6 * blocking;
            let pred = condensed_prediction(&model, hp, hc, blocking);
            let (alpha, beta) = block_coefficients(hp, hc, blocking);
            for k in 1..=hp {
                for j in 0..hc {
                    let block = pred.e.view(((k - 1) * 2 * n, j * m), (2 * n, m));
                    let want_p = &p * alpha[k - 1][j];
                    let want_v = &b_v * beta[k - 1][j];
                    let scale = 1.0 + want_p.amax() + want_v.amax();
                    let err = (block.rows(0, n) - want_p)
                        .amax()
                        .max((block.rows(n, n) - want_v).amax());
                    assert!(
                        err <= 1e-12 * scale,
                        "{name}, b = {blocking}: E[{k}, {j}] off by {err:e}"
                    );
                }
            }
        }
    }
}
