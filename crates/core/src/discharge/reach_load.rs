//! The discharge when a load passes a bounded head (docs/model.md §20). Above the reach the head
//! is beta = c + a e^{-b u} (u = z - z_r) wherever the screened footprint stress exceeds P_c, and
//! the free reach's c above that onset, so the free surface falls at a constant rate down to the
//! onset, then by the closed form of t(u), then as the paper's column filled to z_r:
//!
//! ```text
//! t(u1 -> u2) = tau I(u1, u2),  I = integral_{u2}^{u1} du/sqrt(c + a e^{-b u}),  tau = rho_b A_s/K
//! ```
//!
//! I has a closed form without cancellation for every sign of c and a that keeps the head
//! positive on the interval ([`rise_integral`]).

use std::sync::Arc;

use siloflow_pressure::phi1;

use super::Trajectory;
use crate::bracket;
use crate::ode::Evaluations;

/// The head above the reach under a screened load: beta(u) = c + a e^{-b u}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenedHead {
    /// c (m): the free reach's head less the threshold's share.
    pub constant: f64,
    /// a (m): the footprint stress's share as a head, at the reach.
    pub amplitude: f64,
    /// b = 4B/D_h (1/m).
    pub decay_rate: f64,
}

impl ScreenedHead {
    /// beta(u) (m).
    pub fn at(&self, above: f64) -> f64 {
        self.amplitude
            .mul_add((-self.decay_rate * above).exp(), self.constant)
    }
}

/// A plateau down to the load's onset, the screened rise down to the reach (or an arrest above
/// it), then the discharge below the reach.
#[derive(Debug)]
pub struct LoadedReach {
    /// z0 (m).
    initial_height: f64,
    /// z_r (m).
    reach_height: f64,
    /// u_top = min(z0, z_r + u_c) - z_r, where the screened rise begins (m).
    rise_top: f64,
    /// Where the rise ends above the reach (m): 0, or u* of an arrest.
    rise_end: f64,
    /// The head of the rise.
    head: ScreenedHead,
    /// K = sqrt(2 g) rho_o A_o (kg/(s m^{1/2})).
    flow_scale: f64,
    /// tau = rho_b A_s/K (s/m^{1/2}).
    time_scale: f64,
    /// When the free surface reaches z_r + u_top (s).
    plateau_time: f64,
    /// When it reaches z_r + rise_end (s).
    rise_time: f64,
    /// The discharge of the column filled to z_r; `None` after an arrest above the reach.
    below: Option<Arc<dyn Trajectory>>,
}

impl LoadedReach {
    /// The discharge from `initial_height` (m) above a reach `reach_height` (m) under `head`,
    /// whose onset lies `onset` (m) above the reach, for a column of `mass_per_height` =
    /// rho_b A_s (kg/m) and flow scale `flow_scale` = K; the rise ends `rise_end` above the reach
    /// (0, or an arrest's), followed by `below`.
    pub fn new(
        (initial_height, reach_height): (f64, f64),
        onset: f64,
        head: ScreenedHead,
        (mass_per_height, flow_scale): (f64, f64),
        rise_end: f64,
        below: Option<Arc<dyn Trajectory>>,
    ) -> Self {
        let rise_top = (initial_height - reach_height).min(onset);
        let time_scale = mass_per_height / flow_scale;
        let plateau_head = head.at(rise_top);
        let plateau = initial_height - reach_height - rise_top;
        let plateau_time = if plateau > 0.0 {
            time_scale * plateau / plateau_head.sqrt()
        } else {
            0.0
        };
        let rise_time = plateau_time + time_scale * rise_integral(&head, rise_top, rise_end);
        Self {
            initial_height,
            reach_height,
            rise_top,
            rise_end,
            head,
            flow_scale,
            time_scale,
            plateau_time,
            rise_time,
            below,
        }
    }

    /// u(t) on the rise, plateau_time <= t <= rise_time: the root of t(u_top -> u) = t -
    /// plateau_time, increasing in the bracket [rise_end, rise_top].
    fn rise_height_at(&self, time: f64) -> f64 {
        let elapsed = time - self.plateau_time;
        let residual = |u: f64| {
            let value = elapsed - self.time_scale * rise_integral(&self.head, self.rise_top, u);
            (value, self.time_scale / self.head.at(u).max(0.0).sqrt())
        };
        bracket::solve(residual, self.rise_end, self.rise_top)
    }
}

impl Trajectory for LoadedReach {
    fn duration(&self) -> f64 {
        self.rise_time + self.below.as_ref().map_or(0.0, |below| below.duration())
    }

    fn height_at(&self, time: f64) -> f64 {
        let top = self.reach_height + self.rise_top;
        if time < self.plateau_time {
            let left = 1.0 - time / self.plateau_time;
            left.mul_add(self.initial_height - top, top)
        } else if time < self.rise_time {
            self.reach_height + self.rise_height_at(time)
        } else {
            match &self.below {
                Some(below) => below.height_at(time - self.rise_time),
                None => self.reach_height + self.rise_end,
            }
        }
    }

    fn time_at(&self, height: f64) -> f64 {
        let above = height - self.reach_height;
        if above >= self.rise_top {
            let plateau = self.initial_height - self.reach_height - self.rise_top;
            if plateau > 0.0 {
                (self.initial_height - height) / plateau * self.plateau_time
            } else {
                0.0
            }
        } else if above >= self.rise_end {
            self.plateau_time + self.time_scale * rise_integral(&self.head, self.rise_top, above)
        } else {
            let below = self
                .below
                .as_ref()
                .map_or(0.0, |below| below.time_at(height));
            self.rise_time + below
        }
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        if time <= self.plateau_time {
            self.flow_scale * self.head.at(self.rise_top).max(0.0).sqrt()
        } else if time <= self.rise_time || self.below.is_none() {
            let above = self.rise_height_at(time.min(self.rise_time));
            self.flow_scale * self.head.at(above).max(0.0).sqrt()
        } else {
            self.below
                .as_ref()
                .map_or(0.0, |below| below.flow_rate_at(time - self.rise_time))
        }
    }

    fn evaluations(&self) -> Evaluations {
        Evaluations::rates(2)
            + self
                .below
                .as_ref()
                .map_or_else(Evaluations::default, |below| below.evaluations())
    }
}

/// I(u1, u2) = integral from u2 to u1 >= u2 of du/sqrt(c + a e^{-b u}) (m^{1/2}), for a head
/// positive inside the interval (docs/model.md §20). With s(u) = sqrt(1 + (a/c) e^{-b u}):
///
/// ```text
/// c > 0:       I = [(u1 - u2) + (2/b) ln((1 + s1)/(1 + s2))]/sqrt(c)
/// c <= 0 < a:  I = (2/b) integral_{y1}^{y2} dy/(y^2 - c) = (2/(b k)) atan(k (y2 - y1)/(y1 y2 - c)),
///              y = sqrt(c + a e^{-b u}), k = sqrt(-c)
/// ```
///
/// each written through differences w2 - w1 = w2 b (u1 - u2) phi1(b (u1 - u2)) and ln_1p, so that
/// a -> 0, b -> 0 and a head that vanishes at u2 (an arrest) lose no digits.
pub fn rise_integral(head: &ScreenedHead, u1: f64, u2: f64) -> f64 {
    let span = u1 - u2;
    if span <= 0.0 {
        return 0.0;
    }
    let ScreenedHead {
        constant: c,
        amplitude: a,
        decay_rate: b,
    } = *head;
    let w2 = (-b * u2).exp();
    let w1 = w2 * (-b * span).exp();
    // (w2 - w1)/b = w2 (u1 - u2) phi1(b (u1 - u2)).
    let fall_over_b = w2 * span * phi1(b * span);
    if c > 0.0 {
        let ratio = a / c;
        let s1 = ratio.mul_add(w1, 1.0).max(0.0).sqrt();
        let s2 = ratio.mul_add(w2, 1.0).max(0.0).sqrt();
        // X = (s1 - s2)/(1 + s2), s1 - s2 = -(a/c)(w2 - w1)/(s1 + s2).
        let x_over_b = -ratio * fall_over_b / ((s1 + s2) * (1.0 + s2));
        let x = b * x_over_b;
        let log_ratio = if x == 0.0 { 1.0 } else { x.ln_1p() / x };
        2.0f64.mul_add(x_over_b * log_ratio, span) / c.sqrt()
    } else {
        let y1 = a.mul_add(w1, c).max(0.0).sqrt();
        let y2 = a.mul_add(w2, c).max(0.0).sqrt();
        // (y2 - y1)/b = a (w2 - w1)/(b (y1 + y2)).
        let r_over_b = a * fall_over_b / ((y1 + y2) * y1.mul_add(y2, -c));
        let t = -c * (b * r_over_b).powi(2);
        let arc = if t == 0.0 {
            1.0
        } else {
            t.sqrt().atan() / t.sqrt()
        };
        2.0 * r_over_b * arc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// I by the project's adaptive Gauss-Kronrod quadrature of the integrand itself, a second
    /// method.
    fn numerical(head: &ScreenedHead, u1: f64, u2: f64) -> f64 {
        let integrand = |u: f64| 1.0 / head.at(u).sqrt();
        crate::gauss_kronrod::integrate(integrand, u2, u1, 1e-14)
            .unwrap()
            .0
    }

    /// Every sign of c and a that keeps the head positive, against quadrature.
    #[test]
    fn the_closed_form_is_the_integral() {
        let cases = [
            (0.005, 0.01, 60.0),   // a load that raises the head
            (0.005, -0.002, 60.0), // one that lowers it
            (0.0, 0.01, 60.0),     // no free head
            (-0.0005, 0.01, 60.0), // a threshold beyond the free head
            (0.005, 0.01, 1e-9),   // an almost frictionless wall
            (0.005, 0.0, 60.0),    // no load
        ];
        for (c, a, b) in cases {
            let head = ScreenedHead {
                constant: c,
                amplitude: a,
                decay_rate: b,
            };
            let (u1, u2) = (0.03, 0.002);
            let exact = rise_integral(&head, u1, u2);
            let quadrature = numerical(&head, u1, u2);
            assert!(
                (exact / quadrature - 1.0).abs() < 1e-12,
                "{c} {a} {b}: {exact} {quadrature}"
            );
        }
    }

    /// b = 0 exactly is a constant head, c + a: I = (u1 - u2)/sqrt(c + a).
    #[test]
    fn without_screening_the_head_is_constant() {
        for (c, a) in [(0.005, 0.01), (-0.004, 0.01), (0.005, -0.002)] {
            let head = ScreenedHead {
                constant: c,
                amplitude: a,
                decay_rate: 0.0,
            };
            let expected = 0.028 / (c + a).sqrt();
            let exact = rise_integral(&head, 0.03, 0.002);
            assert!((exact / expected - 1.0).abs() < 1e-14, "{c} {a}");
        }
    }

    /// Where the head vanishes at u2 (an arrest above the reach, c > 0 > a) the integral is
    /// finite: near u*, beta ~ beta'(u*)(u - u*), so I ~ 2 sqrt(span/beta'(u*)).
    #[test]
    fn an_arrest_is_reached_in_finite_time() {
        let (c, a, b): (f64, f64, f64) = (0.005, -0.01, 60.0);
        let arrest = (-a / c).ln() / b;
        let head = ScreenedHead {
            constant: c,
            amplitude: a,
            decay_rate: b,
        };
        let span = 1e-10;
        let slope = -a * b * (-b * arrest).exp();
        let expected = 2.0 * (span / slope).sqrt();
        let exact = rise_integral(&head, arrest + span, arrest);
        assert!((exact / expected - 1.0).abs() < 1e-6, "{exact} {expected}");
    }
}
