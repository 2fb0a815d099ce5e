//! Adaptive Gauss-Kronrod (15, 31) quadrature of a smooth integrand: the discharge time alone,
//! without the piecewise representation that M(t) needs (docs/model.md §6).
//!
//! Each interval gets the 31-point Kronrod rule and the 15-point Gauss rule nested in it; their
//! difference bounds the Gauss rule's error, far above the Kronrod rule's own for a smooth
//! integrand. The interval with the largest difference is halved until the sum of the
//! differences falls below the tolerance, or the interval budget runs out.

/// Kronrod nodes on [-1, 1], the positive half in descending order (the odd-indexed ones, and 0,
/// are the Gauss nodes), from `tools/reference/gauss_kronrod.py`.
const NODES: [f64; 16] = [
    0.998_002_298_693_397_06,
    0.987_992_518_020_485_43,
    0.967_739_075_679_139_13,
    0.937_273_392_400_705_9,
    0.897_264_532_344_081_9,
    0.848_206_583_410_427_22,
    0.790_418_501_442_465_93,
    0.724_417_731_360_170_05,
    0.650_996_741_297_416_97,
    0.570_972_172_608_538_85,
    0.485_081_863_640_239_68,
    0.394_151_347_077_563_37,
    0.299_180_007_153_168_81,
    0.201_194_093_997_434_52,
    0.101_142_066_918_717_5,
    0.0,
];

/// Kronrod weights, matching [`NODES`].
const KRONROD_WEIGHTS: [f64; 16] = [
    0.005_377_479_872_923_349,
    0.015_007_947_329_316_123,
    0.025_460_847_326_715_32,
    0.035_346_360_791_375_846,
    0.044_589_751_324_764_877,
    0.053_481_524_690_928_087,
    0.062_009_567_800_670_64,
    0.069_854_121_318_728_259,
    0.076_849_680_757_720_379,
    0.083_080_502_823_133_021,
    0.088_564_443_056_211_771,
    0.093_126_598_170_825_321,
    0.096_642_726_983_623_679,
    0.099_173_598_721_791_959,
    0.100_769_845_523_875_6,
    0.101_330_007_014_791_55,
];

/// Gauss weights of the nodes `NODES[1], NODES[3], ..., NODES[13]`, then of 0.
const GAUSS_WEIGHTS: [f64; 8] = [
    0.030_753_241_996_117_268,
    0.070_366_047_488_108_125,
    0.107_159_220_467_171_94,
    0.139_570_677_926_154_31,
    0.166_269_205_816_993_93,
    0.186_161_000_015_562_21,
    0.198_431_485_327_111_58,
    0.202_578_241_925_561_27,
];

/// Intervals one integration may use before it reports failure.
const MAX_INTERVALS: usize = 16;

/// The Kronrod estimate on [a, b] and |Kronrod - Gauss|.
fn rule(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let (centre, half) = (0.5 * (a + b), 0.5 * (b - a));
    let middle = f(centre);
    let (mut kronrod, mut gauss) = (KRONROD_WEIGHTS[15] * middle, GAUSS_WEIGHTS[7] * middle);
    for i in 0..15 {
        let pair = f(centre - half * NODES[i]) + f(centre + half * NODES[i]);
        kronrod += KRONROD_WEIGHTS[i] * pair;
        if i % 2 == 1 {
            gauss += GAUSS_WEIGHTS[i / 2] * pair;
        }
    }
    (kronrod * half, ((kronrod - gauss) * half).abs())
}

/// The integral of `f` over [a, b] to relative `tolerance` with its evaluation count, or `None`
/// when the error estimate does not fall below it within [`MAX_INTERVALS`] intervals or a value
/// is not finite.
pub fn integrate(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    tolerance: f64,
) -> Option<(f64, usize)> {
    let mut intervals = vec![(a, b, rule(&mut f, a, b))];
    loop {
        let total: f64 = intervals.iter().map(|(_, _, (value, _))| value).sum();
        let error: f64 = intervals.iter().map(|(_, _, (_, error))| error).sum();
        if !(total.is_finite() && error.is_finite()) {
            return None;
        }
        if error <= tolerance * total.abs() {
            return Some((total, 31 * (2 * intervals.len() - 1)));
        }
        if intervals.len() >= MAX_INTERVALS {
            return None;
        }
        let worst = intervals
            .iter()
            .enumerate()
            .max_by(|x, y| (x.1).2.1.total_cmp(&(y.1).2.1))
            .map_or(0, |(i, _)| i);
        let (lo, hi, _) = intervals.swap_remove(worst);
        let mid = 0.5 * (lo + hi);
        intervals.push((lo, mid, rule(&mut f, lo, mid)));
        intervals.push((mid, hi, rule(&mut f, mid, hi)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The constants, checked by what defines them: the Kronrod rule integrates x^k exactly up to
    /// k = 46 and the Gauss rule up to k = 29, and neither does beyond.
    #[test]
    fn rules_are_exact_to_their_degree() {
        let moment = |weights: &dyn Fn(usize) -> Option<f64>, k: i32| -> f64 {
            (0..16)
                .filter_map(|i| weights(i).map(|w| (w, NODES[i])))
                .map(|(w, x)| {
                    if x == 0.0 {
                        if k == 0 { w } else { 0.0 }
                    } else {
                        w * (x.powi(k) + (-x).powi(k))
                    }
                })
                .sum()
        };
        let kronrod = |i: usize| Some(KRONROD_WEIGHTS[i]);
        let gauss = |i: usize| match i {
            15 => Some(GAUSS_WEIGHTS[7]),
            _ if i % 2 == 1 => Some(GAUSS_WEIGHTS[i / 2]),
            _ => None,
        };
        for k in (0..=46).step_by(2) {
            let exact = 2.0 / f64::from(k + 1);
            assert!((moment(&kronrod, k) - exact).abs() < 4e-16, "Kronrod x^{k}");
            if k <= 28 {
                assert!((moment(&gauss, k) - exact).abs() < 4e-16, "Gauss x^{k}");
            }
        }
        assert!((moment(&kronrod, 64) - 2.0 / 65.0).abs() > 1e-12);
        assert!((moment(&gauss, 30) - 2.0 / 31.0).abs() > 1e-12);
    }

    #[test]
    fn smooth_and_peaked_integrands_to_the_tolerance() {
        let (value, evaluations) = integrate(f64::exp, 0.0, 2.0, 1e-14).unwrap();
        assert!((value / 2f64.exp_m1() - 1.0).abs() < 1e-15);
        assert_eq!(evaluations, 31);
        // A peak needs halving: 1/(1e-4 + t^2) on [0, 1] is atan(100)/0.01.
        let peak = |t: f64| 1.0 / (1e-4 + t * t);
        let exact = 100.0f64.atan() / 0.01;
        let (value, evaluations) = integrate(peak, 0.0, 1.0, 1e-12).unwrap();
        assert!(
            (value / exact - 1.0).abs() < 1e-12,
            "{value} against {exact}"
        );
        assert!(evaluations > 31);
        // Too sharp for the budget, or not finite: no answer rather than a wrong one.
        assert!(integrate(|t| 1.0 / (1e-12 + t * t), 0.0, 1.0, 1e-12).is_none());
        assert!(integrate(|_| f64::NAN, 0.0, 1.0, 1e-12).is_none());
    }
}
