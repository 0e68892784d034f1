//! The first stage's rule helpers: one message per wrong value, in the
//! description's words (`` `path` is …; expected … ``).

use super::*;

pub(super) struct Rules<'r> {
    pub(super) report: &'r mut Reporter,
}

impl Rules<'_> {
    pub(super) fn wrong(&mut self, mark: Mark, path: &str, what: impl AsRef<str>) {
        self.report.error(
            mark,
            format!("`{path}` {}", what.as_ref()),
            format!("expected {}", help(path)),
        );
    }

    /// Whether `v` is absent or passed (as [`Rules::non_negative`]).
    pub(super) fn positive(&mut self, v: &Option<Spanned<f64>>, path: &str) -> bool {
        match v {
            Some(s) if s.value <= 0.0 => {
                self.wrong(s.mark, path, format!("is {}", fmt_num(s.value)));
                false
            }
            Some(s) => self.in_limits(s, path),
            None => true,
        }
    }

    /// Whether `v` is absent or passed (so that a rule built on it runs
    /// only on a value already accepted: one message per wrong value).
    pub(super) fn non_negative(&mut self, v: &Option<Spanned<f64>>, path: &str) -> bool {
        match v {
            Some(s) if s.value < 0.0 => {
                self.wrong(s.mark, path, format!("is {}", fmt_num(s.value)));
                false
            }
            Some(s) => self.in_limits(s, path),
            None => true,
        }
    }

    /// The value inside the range [`limits::of`] gives its field (whether it is).
    pub(super) fn in_limits(&mut self, s: &Spanned<f64>, path: &str) -> bool {
        match limits::of(path).and_then(|l| limits::violation(s.value, l)) {
            Some(why) => {
                self.wrong(s.mark, path, why);
                false
            }
            None => true,
        }
    }

    /// Every element of a list inside its field's range (the first one outside is reported).
    pub(super) fn all_in_limits(&mut self, v: &Option<Spanned<Vec<f64>>>, path: &str) {
        let (Some(s), Some(limit)) = (v, limits::of(path)) else {
            return;
        };
        // A negative value where the least is 0 is the sign rule's to report.
        let signed = |x: f64| !(limit.min == 0.0 && x < 0.0);
        if let Some((i, why)) = s
            .value
            .iter()
            .enumerate()
            .filter(|(_, &x)| signed(x))
            .find_map(|(i, &x)| limits::violation(x, limit).map(|w| (i, w)))
        {
            self.report.error(
                s.mark,
                format!("`{path}[{i}]` {why}"),
                format!("expected {}", help(path)),
            );
        }
    }

    /// A duration in whole control periods (the drive loop counts them in a u32).
    pub(super) fn periods(
        &mut self,
        v: &Option<Spanned<f64>>,
        dt: &Option<Spanned<f64>>,
        path: &str,
    ) {
        if let (Some(t), Some(dt)) = (v, dt) {
            // A value outside its range is the range rule's to report.
            let in_range = limits::of(path).is_none_or(|l| limits::violation(t.value, l).is_none());
            if !in_range || t.value < 0.0 {
                return;
            }
            let periods = t.value / dt.value;
            if dt.value > 0.0 && periods > limits::MAX_COUNT as f64 {
                self.wrong(
                    t.mark,
                    path,
                    format!(
                        "is {} s, {periods:.3e} control periods of `mpc.dt`, more than the {} the drive loop counts",
                        fmt_num(t.value),
                        limits::MAX_COUNT
                    ),
                );
            }
        }
    }

    pub(super) fn count_in(
        &mut self,
        v: &Option<Spanned<usize>>,
        path: &str,
        lo: usize,
        hi: usize,
    ) {
        if let Some(s) = v {
            if s.value < lo || s.value > hi {
                self.wrong(s.mark, path, format!("is {}", s.value));
            }
        }
    }

    pub(super) fn length(
        &mut self,
        v: &Option<Spanned<Vec<f64>>>,
        path: &str,
        len: usize,
        motion: Motion,
    ) -> bool {
        match v {
            Some(s) if s.value.len() != len => {
                self.wrong(
                    s.mark,
                    path,
                    format!(
                        "has {} value{}, a {} robot needs {len}",
                        s.value.len(),
                        if s.value.len() == 1 { "" } else { "s" },
                        motion.name()
                    ),
                );
                false
            }
            Some(_) => true,
            None => false,
        }
    }
}
