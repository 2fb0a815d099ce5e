//! The inertial discharge from the closed form of Y = Q^2 ([`super::squared_flow`],
//! docs/model.md §7) by quadrature of t(z) = int_z^{z0} C dz/sqrt(Y), in two segments: from the
//! top, in sigma = sqrt(z0 - z) (Y ~ z0 - z as the flow starts from rest), across the start-up
//! layer; then down to the end in the end variable of the quasi-static discharge (z = z_r + s^2
//! about the root z_r of Y, the height, or a logarithm).
//!
//! The discharge time comes from Gauss-Kronrod quadrature of each segment ([`RunningTime`]). The
//! start-up time and the peak are roots along the discharge, bracketed between the quadrature's
//! own samples of Y: start-up where Y = 0.99^2 K^2 beta; the peak where dY/dz = 0, which by the
//! equation for Y is where (1 - c lambda) Y = K^2 beta ([`SquaredFlow::turning`]). The piecewise
//! Chebyshev representation that M(t) needs is built on the first such question only.

use std::cell::Cell;

use super::Trajectory;
use super::regularisation::Variable;
use super::running_time::RunningTime;
use super::squared_flow::{Anchor, STARTUP_FRACTION, SquaredFlow};
use crate::inertia::Inertia;
use crate::ode::Evaluations;
use crate::{EndPoint, Model, Outcome, SolveError, bracket};

/// The segment of the discharge from the end of the start-up layer down to the end.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EndMap {
    variable: Variable,
    /// The origin of the variable: the root z_r of Y_s for the square root, 0 for the height,
    /// the segment's top for the logarithm (m).
    origin: f64,
    /// Where the segment starts (m).
    top: f64,
    /// Where the discharge ends (m).
    end: f64,
    /// The origin is a computed root of Y, whose few-ulp residual is removed by evaluating Y
    /// as its exact difference from there (as the quasi-static solver does for beta).
    exact_root: bool,
}

impl EndMap {
    fn height(&self, v: f64) -> f64 {
        match self.variable {
            Variable::SquareRoot => v * v + self.origin,
            Variable::Height => self.origin + v,
            Variable::Logarithm | Variable::LogarithmAbove => self.top * (-v).exp(),
        }
    }

    fn variable_at(&self, z: f64) -> f64 {
        match self.variable {
            Variable::SquareRoot => (z - self.origin).max(0.0).sqrt(),
            Variable::Height => z - self.origin,
            Variable::Logarithm | Variable::LogarithmAbove => (self.top / z).ln(),
        }
    }

    /// |dz/dv|.
    fn stretch(&self, v: f64) -> f64 {
        match self.variable {
            Variable::SquareRoot => 2.0 * v,
            Variable::Height => 1.0,
            Variable::Logarithm | Variable::LogarithmAbove => self.height(v),
        }
    }

    /// The variable's interval, low end first, and whether it grows as the silo empties.
    fn interval(&self) -> (f64, f64, bool) {
        let (a, b) = (self.variable_at(self.end), self.variable_at(self.top));
        match self.variable {
            Variable::Logarithm | Variable::LogarithmAbove => (b, a, true),
            _ => (a, b, false),
        }
    }
}

/// Why the closed form does not apply: the caller then integrates in time.
#[derive(Debug, Clone, PartialEq)]
pub enum Unavailable {
    /// The closed form does not apply to this scene.
    NotApplicable,
    /// It applies, but its quadrature failed.
    Failed(SolveError),
}

/// The two segments' variables and the flow rate along them.
#[derive(Debug, Clone)]
struct Segments {
    flow: SquaredFlow,
    /// sigma at the end of the start segment.
    start_span: f64,
    end_map: EndMap,
    /// The anchor of Y at the end map's origin, when that is a computed root of Y.
    root: Option<Anchor>,
    /// The rest segment's variable at the start segment's end.
    rest_top: f64,
}

impl Segments {
    /// Y at a position (kg^2/s^2), `None` where the closed form fails.
    fn flow_at(&self, position: Position) -> Option<f64> {
        match position {
            Position::Start(sigma) => self.flow.below_top(sigma * sigma),
            Position::Rest(v) => match &self.root {
                Some(anchor) => self.flow.difference(anchor, v * v),
                None => self.flow.at_height(self.end_map.height(v)),
            },
        }
    }

    /// The column height at a position (m).
    fn height(&self, position: Position) -> f64 {
        match position {
            Position::Start(sigma) => self.flow.initial_height - sigma * sigma,
            Position::Rest(v) => self.end_map.height(v),
        }
    }

    /// dt/d(variable) at a position where Y = `y` > 0 (s per unit of the variable).
    fn density(&self, position: Position, y: f64) -> f64 {
        let stretch = match position {
            Position::Start(sigma) => 2.0 * sigma,
            Position::Rest(v) => self.end_map.stretch(v),
        };
        stretch * self.flow.column / y.sqrt()
    }

    /// dt/d(variable), NaN where Y is not positive.
    fn time_density(&self, position: Position) -> f64 {
        match self.flow_at(position) {
            Some(y) if y > 0.0 => self.density(position, y),
            _ => f64::NAN,
        }
    }

    /// A number that grows with the time of a position: sigma in the start segment, then the
    /// start's span plus the distance travelled in the rest's variable.
    fn time_key(&self, position: Position) -> f64 {
        match position {
            Position::Start(sigma) => sigma,
            Position::Rest(v) => self.start_span + (v - self.rest_top).abs(),
        }
    }

    /// The samples nearest before and after time key `key`, if any.
    fn neighbours(&self, samples: &[Sample], key: f64) -> (Option<Sample>, Option<Sample>) {
        let (mut before, mut after) = (None::<Sample>, None::<Sample>);
        for &sample in samples {
            let k = self.time_key(sample.0);
            if k < key && before.is_none_or(|b| k > self.time_key(b.0)) {
                before = Some(sample);
            }
            if k > key && after.is_none_or(|a| k < self.time_key(a.0)) {
                after = Some(sample);
            }
        }
        (before, after)
    }
}

/// A solved inertial discharge by the closed form of Y and quadrature.
#[derive(Debug, Clone)]
pub struct InertialQuadrature {
    segments: Segments,
    /// The time across the start segment, in sigma from 0.
    start: RunningTime,
    /// The time across the rest, in its variable from the low end of its interval.
    rest: RunningTime,
    end: EndPoint,
    peak_flow_rate: f64,
    startup_time: f64,
    /// Evaluations of Y beyond the quadratures' own: roots and the end sample.
    located_evaluations: usize,
}

impl InertialQuadrature {
    /// Solve the inertial discharge of `model` to relative `tolerance`, given the quasi-static
    /// end point `end`.
    pub fn solve(
        model: &Model,
        inertia: Inertia,
        end: &EndPoint,
        tolerance: f64,
    ) -> Result<Self, Unavailable> {
        if !matches!(
            end.outcome,
            Outcome::Emptied | Outcome::Asymptotic | Outcome::Arrested
        ) {
            return Err(Unavailable::NotApplicable);
        }
        let flow = SquaredFlow::new(model, inertia).ok_or(Unavailable::NotApplicable)?;
        let z0 = model.initial_height;
        let (end_map, end) = Self::end_map(&flow, end, z0)?;
        let start_depth = flow.layer_depth().min(0.5 * (z0 - end.height));
        let end_map = EndMap {
            top: z0 - start_depth,
            ..end_map
        };
        let root = end_map.exact_root.then(|| flow.anchor(end_map.origin));
        let segments = Segments {
            flow,
            start_span: start_depth.sqrt(),
            end_map,
            root,
            rest_top: end_map.variable_at(end_map.top),
        };
        // The quadratures' samples of Y, in no order: the scan for the start-up and the peak.
        let mut samples = vec![(Position::Start(0.0), 0.0)];
        let mut invalid = false;
        let mut sampled = |position: Position| match segments.flow_at(position) {
            Some(y) if y > 0.0 => {
                samples.push((position, y));
                segments.density(position, y)
            }
            _ => {
                invalid = true;
                f64::NAN
            }
        };
        let start = RunningTime::new(
            |sigma| sampled(Position::Start(sigma)),
            0.0,
            segments.start_span,
            tolerance,
        );
        let (lo, hi, increases) = segments.end_map.interval();
        let rest = RunningTime::new(|v| sampled(Position::Rest(v)), lo, hi, tolerance);
        let (start, rest) = match (start, rest) {
            _ if invalid => return Err(Unavailable::NotApplicable),
            (Ok(s), Ok(r)) => (s, r),
            (Err(e), _) | (_, Err(e)) => return Err(Unavailable::Failed(e)),
        };
        let end_position = Position::Rest(if increases { hi } else { lo });
        let end_flow = segments.flow_at(end_position).unwrap_or(0.0).max(0.0);
        samples.push((end_position, end_flow));
        let mut solution = Self {
            segments,
            start,
            rest,
            end,
            peak_flow_rate: 0.0,
            startup_time: 0.0,
            located_evaluations: 1,
        };
        let counted = Cell::new(0);
        solution.startup_time = solution.locate_startup(&samples, &counted);
        solution.peak_flow_rate = solution.locate_peak(&samples, &counted);
        solution.located_evaluations += counted.get();
        Ok(solution)
    }

    /// The end of the inertial discharge and its variable: about the root of Y where the grains
    /// stop (near the quasi-static arrest, slightly below it: inertia carries the column on), or
    /// where Y_s vanishes at the end (or just below the base under a small load), the height where
    /// Y stays large, a logarithm for q = 1.
    fn end_map(
        flow: &SquaredFlow,
        end: &EndPoint,
        z0: f64,
    ) -> Result<(EndMap, EndPoint), Unavailable> {
        let map = |variable, origin, end: f64| EndMap {
            variable,
            origin,
            top: z0,
            end,
            exact_root: false,
        };
        let emptied = EndPoint {
            outcome: Outcome::Emptied,
            height: 0.0,
        };
        match end.outcome {
            Outcome::Asymptotic => return Ok((map(Variable::Logarithm, 0.0, end.height), *end)),
            Outcome::Arrested => {
                if let Some(root) = Self::arrest(flow, end.height)? {
                    let end = EndPoint {
                        outcome: Outcome::Arrested,
                        height: root,
                    };
                    let exact = EndMap {
                        exact_root: true,
                        ..map(Variable::SquareRoot, root, root)
                    };
                    return Ok((exact, end));
                }
                // Inertia carries the column past the quasi-static arrest to the base.
            }
            _ => {}
        }
        let base = flow.at_height(0.0).ok_or(Unavailable::NotApplicable)?;
        if base == 0.0 {
            return Ok((map(Variable::SquareRoot, 0.0, 0.0), emptied));
        }
        if base < 0.0 {
            return Err(Unavailable::NotApplicable);
        }
        // Y(0) > 0: the root of Y_s below the base, if it is within one fill height.
        let slope = |z: f64| flow.amplitude * flow.balance.head_slope(z) / (1.0 - flow.theta);
        let value = |z: f64| flow.manifold(z).unwrap_or(f64::NAN);
        if !(slope(0.0) > 0.0) || flow.homogeneous_fraction(z0) > 1e-3 {
            return Ok((map(Variable::Height, 0.0, 0.0), emptied));
        }
        let reach = z0.min(if flow.balance.decay_rate > 0.0 {
            1.0 / flow.balance.decay_rate
        } else {
            f64::INFINITY
        });
        let mut depth = 2.0 * base / slope(0.0);
        while depth <= reach {
            if value(-depth) <= 0.0 {
                let root = bracket::solve(|z| (value(z), slope(z)), -depth, 0.0);
                if root < 0.0 {
                    return Ok((map(Variable::SquareRoot, root, 0.0), emptied));
                }
                break;
            }
            depth *= 2.0;
        }
        Ok((map(Variable::Height, 0.0, 0.0), emptied))
    }

    /// The first root of Y below the quasi-static arrest `resting` (m), where the grains stop;
    /// `None` if Y stays positive down to the base.
    fn arrest(flow: &SquaredFlow, resting: f64) -> Result<Option<f64>, Unavailable> {
        let y = |z: f64| flow.at_height(z).unwrap_or(f64::NAN);
        let at_rest = y(resting);
        if !(at_rest > 0.0) {
            return Err(Unavailable::NotApplicable);
        }
        let mut step = 4.0 * flow.relaxation_length(resting).max(1e-9 * resting);
        loop {
            let below = resting - step;
            if below <= 0.0 {
                return if y(0.0) < 0.0 {
                    Ok(Some(bracket::solve_unsloped(y, 0.0, resting)))
                } else {
                    Ok(None)
                };
            }
            let value = y(below);
            if value.is_nan() {
                return Err(Unavailable::NotApplicable);
            }
            if value < 0.0 {
                return Ok(Some(bracket::solve_unsloped(y, below, resting)));
            }
            step *= 2.0;
        }
    }

    /// Where and how the discharge ends.
    pub fn end(&self) -> EndPoint {
        self.end
    }

    fn start_density(&self) -> impl Fn(f64) -> f64 + '_ {
        |sigma| self.segments.time_density(Position::Start(sigma))
    }

    fn rest_density(&self) -> impl Fn(f64) -> f64 + '_ {
        |v| self.segments.time_density(Position::Rest(v))
    }

    /// The time at rest-segment variable `v` (s).
    fn time_at_variable(&self, v: f64) -> f64 {
        let (_, _, increases) = self.segments.end_map.interval();
        let running = self.rest.running(self.rest_density(), v);
        let within = if increases {
            running
        } else {
            self.rest.total() - running
        };
        self.start.total() + within
    }

    /// The time at a position (s): by quadrature to it until the representation is built.
    fn time_of(&self, position: Position, counted: &Cell<usize>) -> f64 {
        let (_, _, increases) = self.segments.end_map.interval();
        match position {
            Position::Start(sigma) => {
                let (time, evaluations) = self.start.partial(self.start_density(), sigma);
                counted.set(counted.get() + evaluations);
                time
            }
            Position::Rest(v) => {
                let (part, evaluations) = self.rest.partial(self.rest_density(), v);
                counted.set(counted.get() + evaluations);
                let within = if increases {
                    part
                } else {
                    self.rest.total() - part
                };
                self.start.total() + within
            }
        }
    }

    /// Where the discharge is at `time` in (0, T): in the start segment (sigma) or the rest (v).
    fn locate(&self, time: f64) -> Position {
        if time <= self.start.total() {
            Position::Start(self.start.invert(self.start_density(), time))
        } else {
            let within = time - self.start.total();
            let (_, _, increases) = self.segments.end_map.interval();
            Position::Rest(if increases {
                self.rest.invert(self.rest_density(), within)
            } else {
                self.rest
                    .invert(self.rest_density(), self.rest.total() - within)
            })
        }
    }

    /// The root of `f` between two positions in time order, with f(before) < 0 <= f(after).
    fn root_between(
        &self,
        before: Position,
        after: Position,
        f: &impl Fn(Position) -> f64,
    ) -> Position {
        match (before, after) {
            (Position::Start(a), Position::Start(b)) => {
                Position::Start(bracket::solve_unsloped(|s| f(Position::Start(s)), a, b))
            }
            (Position::Rest(a), Position::Rest(b)) => {
                let (lo, hi, sign) = if a < b { (a, b, 1.0) } else { (b, a, -1.0) };
                Position::Rest(bracket::solve_unsloped(
                    |v| sign * f(Position::Rest(v)),
                    lo,
                    hi,
                ))
            }
            (Position::Start(_), Position::Rest(_)) => {
                let boundary = Position::Start(self.segments.start_span);
                if f(boundary) >= 0.0 {
                    self.root_between(before, boundary, f)
                } else {
                    self.root_between(Position::Rest(self.segments.rest_top), after, f)
                }
            }
            (Position::Rest(_), Position::Start(_)) => after,
        }
    }

    /// Y at a position, counted.
    fn counted_flow(&self, position: Position, counted: &Cell<usize>) -> f64 {
        counted.set(counted.get() + 1);
        self.segments.flow_at(position).unwrap_or(0.0)
    }

    /// The first time Q reaches 99 % of the quasi-static Q(M) (s): the root of
    /// Y - 0.99^2 K^2 beta before the first sample where it is not negative; the discharge time
    /// if it is never reached.
    fn locate_startup(&self, samples: &[Sample], counted: &Cell<usize>) -> f64 {
        let target = STARTUP_FRACTION * STARTUP_FRACTION;
        let segments = &self.segments;
        let excess =
            |p: Position, y: f64| y - target * segments.flow.quasi_static(segments.height(p));
        let first = samples
            .iter()
            .filter(|(p, y)| excess(*p, *y) >= 0.0)
            .min_by(|a, b| segments.time_key(a.0).total_cmp(&segments.time_key(b.0)));
        let Some(&(after, _)) = first else {
            return self.discharge_time();
        };
        let (before, _) = segments.neighbours(samples, segments.time_key(after));
        let before = before.map_or(Position::Start(0.0), |b| b.0);
        let f = |p: Position| excess(p, self.counted_flow(p, counted));
        self.time_of(self.root_between(before, after, &f), counted)
    }

    /// The largest Q (kg/s): at the largest sample of Y, or where Y turns between its
    /// neighbours (exact to second order in the turning point's error).
    fn locate_peak(&self, samples: &[Sample], counted: &Cell<usize>) -> f64 {
        let segments = &self.segments;
        let Some(&(here, sampled)) = samples.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else {
            return 0.0;
        };
        let (before, after) = segments.neighbours(samples, segments.time_key(here));
        let (Some((before, _)), Some((after, _))) = (before, after) else {
            return sampled.max(0.0).sqrt();
        };
        // Y rises while Y < K^2 beta/(1 - c lambda) and falls beyond (the equation for Y).
        let flow = &segments.flow;
        let rising = |p: Position| self.counted_flow(p, counted) - flow.turning(segments.height(p));
        let at_best = sampled - flow.turning(segments.height(here));
        let (lo, hi) = if at_best < 0.0 {
            (here, after)
        } else {
            (before, here)
        };
        let turning_point = if rising(lo) < 0.0 && rising(hi) >= 0.0 {
            segments.flow_at(self.root_between(lo, hi, &rising))
        } else {
            None
        };
        turning_point.unwrap_or(0.0).max(sampled).sqrt()
    }

    /// The discharge time (s).
    fn discharge_time(&self) -> f64 {
        self.start.total() + self.rest.total()
    }
}

impl Trajectory for InertialQuadrature {
    fn duration(&self) -> f64 {
        self.discharge_time()
    }

    fn height_at(&self, time: f64) -> f64 {
        self.segments.height(self.locate(time))
    }

    fn time_at(&self, height: f64) -> f64 {
        let depth = self.segments.flow.initial_height - height;
        let span = self.segments.start_span;
        if depth <= span * span {
            self.start
                .running(self.start_density(), depth.max(0.0).sqrt())
        } else {
            self.time_at_variable(self.segments.end_map.variable_at(height))
        }
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        let position = self.locate(time);
        self.segments
            .flow_at(position)
            .unwrap_or(0.0)
            .max(0.0)
            .sqrt()
    }

    fn evaluations(&self) -> Evaluations {
        Evaluations::rates(
            self.start.evaluations() + self.rest.evaluations() + self.located_evaluations,
        )
    }

    fn peak_flow_rate(&self) -> Option<f64> {
        Some(self.peak_flow_rate)
    }

    fn startup_time(&self) -> Option<f64> {
        Some(self.startup_time)
    }
}

/// A position and Y there (kg^2/s^2).
type Sample = (Position, f64);

/// A place along the discharge in one of the two segments' variables.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Position {
    Start(f64),
    Rest(f64),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scene;

    fn default_with_inertia() -> InertialQuadrature {
        let mut scene = Scene::paper();
        scene.balance.inertia = true;
        let model = scene.resolve().unwrap();
        let inertia = model.inertia.unwrap();
        InertialQuadrature::solve(&model, inertia, &EndPoint::of(&model), 1e-12).unwrap()
    }

    /// The height of the largest Y on a uniform scan of 20,001 heights, refined by golden-section
    /// search, and Q there: a second method for the peak, blind to the equation for Y.
    fn scanned_peak(solution: &InertialQuadrature) -> (f64, f64) {
        let flow = &solution.segments.flow;
        let y = |z: f64| flow.at_height(z).unwrap();
        let (top, n) = (flow.initial_height, 20_000);
        let step = top / f64::from(n);
        let best = (1..n)
            .max_by(|&i, &j| y(f64::from(i) * step).total_cmp(&y(f64::from(j) * step)))
            .unwrap();
        let (mut a, mut b) = (f64::from(best - 1) * step, f64::from(best + 1) * step);
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..100 {
            let (c, d) = (b - ratio * (b - a), a + ratio * (b - a));
            if y(c) >= y(d) {
                b = d;
            } else {
                a = c;
            }
        }
        let z = 0.5 * (a + b);
        (z, y(z).sqrt())
    }

    /// Given a few samples, far too few for the largest to stand for the peak, the peak comes
    /// from the turning point of Y between them.
    #[test]
    fn the_peak_is_the_turning_point_between_coarse_samples() {
        let solution = default_with_inertia();
        let (height, expected) = scanned_peak(&solution);
        let segments = &solution.segments;
        let sample = |p: Position| (p, segments.flow_at(p).unwrap());
        let rest = |z: f64| sample(Position::Rest(segments.end_map.variable_at(z)));
        let top = segments.flow.initial_height;
        let coarse = [
            sample(Position::Start(0.0)),
            sample(Position::Start(segments.start_span)),
            rest(height + 0.2 * (top - height)),
            rest(0.5 * height),
        ];
        let counted = Cell::new(0);
        let peak = solution.locate_peak(&coarse, &counted);
        assert!(
            (peak / expected - 1.0).abs() < 1e-14,
            "{peak} against {expected}"
        );
        assert!(counted.get() > 0);
        let sampled = coarse.iter().map(|s| s.1).fold(0.0, f64::max).sqrt();
        assert!(
            (sampled / expected - 1.0).abs() > 1e-12,
            "the samples alone suffice"
        );
        // And the solution's own peak, from all its samples, is the same.
        assert!((solution.peak_flow_rate / expected - 1.0).abs() < 1e-14);
    }

    /// The start-up time from two samples around it: the root of Y - 0.99^2 K^2 beta, then the
    /// time to it, agree with the solution's own (from all its samples).
    #[test]
    fn the_start_up_is_a_root_between_coarse_samples() {
        let solution = default_with_inertia();
        let segments = &solution.segments;
        let span = segments.start_span;
        let coarse = [
            (Position::Start(0.0), 0.0),
            (
                Position::Start(span),
                segments.flow_at(Position::Start(span)).unwrap(),
            ),
        ];
        let startup = solution.locate_startup(&coarse, &Cell::new(0));
        assert!((startup / solution.startup_time - 1.0).abs() < 1e-13);
    }
}
