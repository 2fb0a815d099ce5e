//! A top load through a bounded head (docs/model.md §20): the plug above the reach passes a share
//! phi of the footprint's stress unscreened and the rest screened as the slice equation's
//! homogeneous part, s times faster than Walters' static rate; the column the orifice feels takes
//! a share of it beyond a threshold as the pressure on its top.
//!
//! ```text
//! P_r(u) = (rho_b g z_r/P_ref) max(P_f [phi + (1 - phi) e^{-b u}] - P_c, 0),
//! u = max(z - z_r, 0),  b = s 4B/D_h
//! ```
//!
//! Written as max(P_s e^{-b u} - P_n, 0) with P_s = (1 - phi) P_f and P_n = P_c - phi P_f: the
//! form of phi = 0, s = 1, whose rise the discharge writes in closed form.

use siloflow_check::{self as check, FieldError};

use crate::ThroughReach;

/// The largest P_ref or P_c a scene may give (Pa): the range of a top load's surcharge.
const MAX_PRESSURE: f64 = crate::load::MAX_TOP_PRESSURE;

/// The largest screening factor s: a decay length a thousandth of Walters'.
const MAX_SCREENING_FACTOR: f64 = 1e3;

/// The load through a bounded head of one scene, in plain numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachLoad {
    /// P_s = (1 - phi) P_f, the part of the footprint's stress on the plug's top (P_f, §19) that
    /// the plug screens (Pa).
    pub screened_pressure: f64,
    /// b = s 4B/D_h, the decay rate of the screened stress down the plug (1/m, §3).
    pub decay_rate: f64,
    /// rho_b g z_r/P_ref: the share of the excess stress the reach column takes.
    pub share: f64,
    /// P_n = P_c - phi P_f, the threshold less the unscreened stress (Pa; negative where the
    /// unscreened stress alone exceeds P_c).
    pub net_threshold: f64,
}

impl ReachLoad {
    /// The load of `through` for footprint pressure `footprint_pressure` (Pa), Walters' decay
    /// rate `decay_rate` = 4B/D_h (1/m), reach `reach_height` (m) and unit weight `unit_weight`
    /// = rho_b g (N/m^3); field paths relative to `[load]`.
    pub fn new(
        through: ThroughReach,
        footprint_pressure: f64,
        decay_rate: f64,
        reach_height: f64,
        unit_weight: f64,
    ) -> Result<Self, FieldError> {
        let Some(reference) = through.reference_pressure else {
            return Err(FieldError::missing(
                "reach_reference_pressure",
                "given (Pa) with a head bounded by a reach: the footprint stress that doubles \
                 the weight of the column the orifice feels (docs/model.md §20)",
            ));
        };
        let reference =
            check::positive_at_most("reach_reference_pressure", reference, MAX_PRESSURE, "Pa")?;
        let threshold = check::non_negative_at_most(
            "reach_threshold_pressure",
            through.threshold_pressure.unwrap_or(0.0),
            MAX_PRESSURE,
            "Pa",
        )?;
        let unscreened = check::non_negative_at_most(
            "reach_unscreened_share",
            through.unscreened_share.unwrap_or(0.0),
            1.0,
            "dimensionless, the share of the footprint stress the plug passes unscreened",
        )?;
        let screening = check::positive_at_most(
            "reach_screening_factor",
            through.screening_factor.unwrap_or(1.0),
            MAX_SCREENING_FACTOR,
            "dimensionless, the screened stress's decay rate over Walters' 4B/D_h",
        )?;
        let load = Self {
            screened_pressure: (1.0 - unscreened) * footprint_pressure,
            decay_rate: screening * decay_rate,
            share: unit_weight * reach_height / reference,
            net_threshold: (-unscreened).mul_add(footprint_pressure, threshold),
        };
        // The reach column's top pressure is a load like any other: at most MAX_TOP_PRESSURE.
        if load.pressure(0.0) > MAX_PRESSURE {
            let least =
                unit_weight * reach_height * (footprint_pressure - threshold) / MAX_PRESSURE;
            return Err(FieldError::new(
                "reach_reference_pressure",
                reference,
                &format!(
                    ">= {least:e} (Pa) under this load: the reach column's top pressure \
                     rho_b g z_r (P_f - P_c)/P_ref must not exceed {MAX_PRESSURE:e} Pa"
                ),
            ));
        }
        Ok(load)
    }

    /// P_r, the pressure on the reach column's top when the free surface stands `above` (m)
    /// over the reach (Pa): the screened footprint stress beyond P_c, times the share.
    pub fn pressure(&self, above: f64) -> f64 {
        self.share * self.excess(above)
    }

    /// dP_r/du at `above` (Pa/m): -b share P_s e^{-b u} while the excess is positive, else 0.
    pub fn pressure_slope(&self, above: f64) -> f64 {
        if self.excess(above) > 0.0 {
            -self.decay_rate * self.share * self.screened(above)
        } else {
            0.0
        }
    }

    /// u_c, the height above the reach where the stress falls to P_c (m): above it the reach
    /// column feels no load; infinite when it never does (P_n <= 0, or b = 0 with P_s > P_n), 0
    /// when P_s <= P_n.
    pub fn onset(&self) -> f64 {
        if self.screened_pressure <= self.net_threshold {
            0.0
        } else if self.net_threshold <= 0.0 || self.decay_rate == 0.0 {
            f64::INFINITY
        } else {
            (self.screened_pressure / self.net_threshold).ln() / self.decay_rate
        }
    }

    /// P_s e^{-b u} (Pa).
    fn screened(&self, above: f64) -> f64 {
        self.screened_pressure * (-self.decay_rate * above.max(0.0)).exp()
    }

    /// max(P_s e^{-b u} - P_n, 0) (Pa).
    fn excess(&self, above: f64) -> f64 {
        (self.screened(above) - self.net_threshold).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(threshold: f64) -> ReachLoad {
        let through = ThroughReach {
            reference_pressure: Some(400.0),
            threshold_pressure: Some(threshold),
            ..ThroughReach::default()
        };
        ReachLoad::new(through, 1000.0, 50.0, 0.01, 1.4e4).unwrap()
    }

    /// P_r = (rho_b g z_r/P_ref)(P_f e^{-b u} - P_c) written out, and 0 above the onset.
    #[test]
    fn the_pressure_is_the_screened_excess_times_the_share() {
        let l = load(100.0);
        let share = 1.4e4 * 0.01 / 400.0;
        assert!((l.pressure(0.0) / (share * 900.0) - 1.0).abs() < 1e-15);
        let u: f64 = 0.02;
        let expected = share * (1000.0 * (-50.0 * u).exp() - 100.0);
        assert!((l.pressure(u) / expected - 1.0).abs() < 1e-14);
        let onset = 10f64.ln() / 50.0_f64;
        assert!((l.onset() / onset - 1.0).abs() < 1e-15);
        assert_eq!(l.pressure(onset * 1.001), 0.0);
        assert_eq!(l.pressure_slope(onset * 1.001), 0.0);
        // Below the reach the column feels the unscreened excess.
        assert_eq!(l.pressure(-1.0), l.pressure(0.0));
    }

    /// The slope against a central difference.
    #[test]
    fn the_slope_is_the_derivative() {
        let l = load(50.0);
        let (u, du) = (0.01, 1e-7);
        let difference = (l.pressure(u + du) - l.pressure(u - du)) / (2.0 * du);
        assert!((l.pressure_slope(u) / difference - 1.0).abs() < 1e-7);
    }

    #[test]
    fn a_threshold_above_the_footprint_stress_passes_nothing() {
        let through = ThroughReach {
            reference_pressure: Some(400.0),
            threshold_pressure: Some(2000.0),
            ..ThroughReach::default()
        };
        let l = ReachLoad::new(through, 1000.0, 50.0, 0.01, 1.4e4).unwrap();
        assert_eq!((l.pressure(0.0), l.onset()), (0.0, 0.0));
        assert_eq!(load(0.0).onset(), f64::INFINITY);
    }

    #[test]
    fn the_pressures_are_checked_by_name() {
        let refused = |reference, threshold| {
            let through = ThroughReach {
                reference_pressure: reference,
                threshold_pressure: threshold,
                ..ThroughReach::default()
            };
            ReachLoad::new(through, 1.0, 1.0, 1.0, 1.0)
                .unwrap_err()
                .field
        };
        assert_eq!(refused(None, Some(1.0)), "reach_reference_pressure");
        assert_eq!(refused(Some(0.0), None), "reach_reference_pressure");
        assert_eq!(refused(Some(f64::NAN), None), "reach_reference_pressure");
        assert_eq!(refused(Some(1.0), Some(-1.0)), "reach_threshold_pressure");
        assert_eq!(
            refused(Some(1.0), Some(f64::INFINITY)),
            "reach_threshold_pressure"
        );
        // A reference so small that the reach column's top pressure leaves the loads' range:
        // P_ref >= rho_b g z_r P_f/1e12 = 1.4e4 0.01 1e3/1e12 = 1.4e-7 Pa.
        let through = ThroughReach {
            reference_pressure: Some(1e-300),
            threshold_pressure: None,
            ..ThroughReach::default()
        };
        let error = ReachLoad::new(through, 1e3, 1.0, 0.01, 1.4e4).unwrap_err();
        assert_eq!(error.field, "reach_reference_pressure");
        assert!(error.to_string().contains(">= 1.4"), "{error}");
        assert!(error.to_string().contains("e-7 (Pa)"), "{error}");
    }
}
