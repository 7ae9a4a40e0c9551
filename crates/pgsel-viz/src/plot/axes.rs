//! Linear scales, round tick values and their labels.

/// A linear map from the values `lo..=hi` to the pixels `p_lo..=p_hi` (`p_hi` may be
/// smaller than `p_lo`, as for a y axis).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Scale {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    p_lo: f64,
    p_hi: f64,
}

impl Scale {
    /// A scale over the finite `values` and 0 if `with_zero`, padded by `pad` of the span
    /// on each side; `-1..1` when there is nothing to span.
    pub(crate) fn fit(
        values: impl IntoIterator<Item = f64>,
        with_zero: bool,
        pad: f64,
        (p_lo, p_hi): (f64, f64),
    ) -> Self {
        let (mut lo, mut hi) = if with_zero {
            (0.0f64, 0.0f64)
        } else {
            (f64::INFINITY, f64::NEG_INFINITY)
        };
        for v in values.into_iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !(lo.is_finite() && hi.is_finite()) {
            (lo, hi) = (-1.0, 1.0);
        }
        let span = hi - lo;
        if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
            let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            (lo, hi) = (lo - d, hi + d);
        } else {
            (lo, hi) = (lo - pad * span, hi + pad * span);
        }
        Self { lo, hi, p_lo, p_hi }
    }

    /// The pixel of `v`.
    pub(crate) fn px(&self, v: f64) -> f64 {
        self.p_lo + (v - self.lo) / (self.hi - self.lo) * (self.p_hi - self.p_lo)
    }

    /// The pixel of `v`, rounded.
    pub(crate) fn pxi(&self, v: f64) -> i32 {
        self.px(v).round() as i32
    }

    /// Round tick values (steps of 1, 2 or 5 × 10^k) inside the range, about `target` of
    /// them, with the number of decimals that shows the step.
    pub(crate) fn ticks(&self, target: usize) -> (Vec<f64>, usize) {
        let span = self.hi - self.lo;
        let raw = span / target.max(1) as f64;
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|f| f * mag)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * mag);
        let first = (self.lo / step).ceil() as i64;
        let last = (self.hi / step).floor() as i64;
        let ticks = (first..=last)
            .map(|k| {
                let v = k as f64 * step;
                if v.abs() < step * 1e-9 {
                    0.0
                } else {
                    v
                }
            })
            .collect();
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        (ticks, decimals)
    }
}

/// A tick label: fixed decimals in a readable range, else `1.5e-4`.
pub(crate) fn fmt_tick(v: f64, decimals: usize) -> String {
    let a = v.abs();
    if v != 0.0 && !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    } else {
        format!("{v:.decimals$}", decimals = decimals.min(4))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        let s = Scale::fit([-1.7, 2.3], true, 0.0, (100.0, 0.0));
        let (t, d) = s.ticks(5);
        assert_eq!(t, vec![-1.0, 0.0, 1.0, 2.0]);
        assert_eq!(d, 0);
        assert_eq!(s.pxi(s.lo), 100);
        assert_eq!(s.pxi(s.hi), 0);
        let s = Scale::fit([0.012, 0.019], false, 0.0, (0.0, 1.0));
        let (t, d) = s.ticks(5);
        assert!(
            t.len() >= 3 && t.iter().all(|v| (0.012..=0.019).contains(v)),
            "{t:?}"
        );
        assert_eq!(d, 3);
        assert_eq!(fmt_tick(2.5e-5, 6), "2.5e-5");
        assert_eq!(fmt_tick(-0.5, 1), "-0.5");
        // Nothing to span: still a range.
        let s = Scale::fit([0.0, 0.0], true, 0.1, (0.0, 1.0));
        assert!(s.lo < 0.0 && s.hi > 0.0);
    }
}
