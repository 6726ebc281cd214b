//! A free stream given as a record: measured or designed velocities at given times, passed
//! through by the cubic spline that interpolates them (periodic when the record is one period
//! of a repeating wave, natural when it is run once through), so that the column's forcing,
//! the spline's derivative, is continuous and the column's top follows the record itself
//! (docs/physics.md §5, `flow.shape = "series"`).

use std::fmt;

/// How a record goes on past its last time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Repeat {
    /// The rows are one period, the last closing it; the wave repeats with that period.
    Periodic,
    /// The rows are run once; past the last time the free stream holds its last velocity.
    Once,
}

/// What is wrong with a record's rows. `row` counts from 0, the caller's first row of values.
#[derive(Clone, Debug, PartialEq)]
pub enum RecordError {
    /// Fewer than four rows: a cubic spline needs them.
    TooShort(usize),
    /// A time or a velocity that is not a finite number.
    NotFinite { row: usize },
    /// A time not after the row before's.
    NotIncreasing { row: usize, time: f64, before: f64 },
    /// The first velocity is not zero: the column and the bed start at rest. `crossing` is
    /// the first row where the velocity changes sign, where there is one.
    StartsMoving { velocity: f64, crossing: Option<usize> },
    /// A periodic record whose last velocity does not close the period.
    NotClosed { first: f64, last: f64 },
    /// A periodic record with a mean flow (a current), which the wave's forcing cannot carry.
    Mean { mean: f64 },
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecordError::TooShort(n) => write!(f, "{n} rows: a series needs at least 4 rows of time and velocity"),
            RecordError::NotFinite { .. } => write!(f, "a time or velocity is not a finite number"),
            RecordError::NotIncreasing { time, before, .. } => write!(
                f,
                "time {time} s is not after the row before's {before} s: times must increase; sort the rows and drop repeats"
            ),
            RecordError::StartsMoving { velocity, .. } => write!(
                f,
                "the series starts at u = {velocity} m/s; the column and the bed start at rest, so its first velocity \
                 must be 0 (within 1 % of its amplitude): start the record at a zero crossing, or prepend a ramp from rest"
            ),
            RecordError::NotClosed { first, last } => write!(
                f,
                "the last velocity {last} m/s does not close the period begun at {first} m/s: a periodic series lists one \
                 whole period, its last row at the period's end (u as at its start, within 1 % of its amplitude); add that \
                 row or set flow.series_repeat = \"once\""
            ),
            RecordError::Mean { mean } => write!(
                f,
                "the period's mean velocity is {mean} m/s, more than 1 % of its amplitude: a wave has no mean; subtract it \
                 from the velocities and give it as flow.current, which drives it by its own mean pressure gradient"
            ),
        }
    }
}

impl std::error::Error for RecordError {}

impl RecordError {
    /// The row the error is on, counted from 0, where it is on one.
    pub fn row(&self) -> Option<usize> {
        match self {
            RecordError::NotFinite { row } | RecordError::NotIncreasing { row, .. } => Some(*row),
            _ => None,
        }
    }
}

/// A record of the free stream, interpolated by a cubic spline through its rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Times, s, from 0 (the record's first time is moved there).
    times: Vec<f64>,
    /// Velocities, m/s, one per time.
    velocities: Vec<f64>,
    /// The spline's second derivative at each time, m/s³.
    curvature: Vec<f64>,
    /// How the record goes on past its last time.
    repeat: Repeat,
}

impl Record {
    /// The spline through velocities `velocities` (m/s) at times `times` (s, increasing;
    /// the first is the start, t = 0), repeated as `repeat` says. A record must start at rest
    /// (|u| within 1 % of its amplitude) and, when periodic, close its period the same way and
    /// have no mean (within 1 % of its amplitude: that is a current, `flow.current`).
    pub fn new(times: &[f64], velocities: &[f64], repeat: Repeat) -> Result<Record, RecordError> {
        assert_eq!(times.len(), velocities.len(), "a time per velocity");
        let n = times.len();
        if let Some(row) = (0..n).find(|&i| !times[i].is_finite() || !velocities[i].is_finite()) {
            return Err(RecordError::NotFinite { row });
        }
        if let Some(row) = (1..n).find(|&i| times[i] <= times[i - 1]) {
            return Err(RecordError::NotIncreasing {
                row,
                time: times[row],
                before: times[row - 1],
            });
        }
        if n < 4 {
            return Err(RecordError::TooShort(n));
        }
        let hi = velocities.iter().cloned().fold(f64::MIN, f64::max);
        let lo = velocities.iter().cloned().fold(f64::MAX, f64::min);
        let tolerance = 0.01 * 0.5 * (hi - lo);
        if velocities[0].abs() > tolerance {
            let crossing =
                (1..n).find(|&i| velocities[i] == 0.0 || velocities[i].signum() != velocities[i - 1].signum());
            return Err(RecordError::StartsMoving {
                velocity: velocities[0],
                crossing,
            });
        }
        let mut velocities = velocities.to_vec();
        if repeat == Repeat::Periodic {
            if (velocities[n - 1] - velocities[0]).abs() > tolerance {
                return Err(RecordError::NotClosed {
                    first: velocities[0],
                    last: velocities[n - 1],
                });
            }
            velocities[n - 1] = velocities[0];
        }
        let times: Vec<f64> = times.iter().map(|t| t - times[0]).collect();
        let curvature = match repeat {
            Repeat::Periodic => periodic_curvature(&times, &velocities),
            Repeat::Once => natural_curvature(&times, &velocities),
        };
        let record = Record {
            times,
            velocities,
            curvature,
            repeat,
        };
        if repeat == Repeat::Periodic && record.mean().abs() > tolerance {
            return Err(RecordError::Mean { mean: record.mean() });
        }
        Ok(record)
    }

    /// The rows as the spline passes through them: times from 0 (s) and velocities (m/s).
    pub fn rows(&self) -> (&[f64], &[f64]) {
        (&self.times, &self.velocities)
    }

    /// The record's length, s: its period when periodic.
    pub fn span(&self) -> f64 {
        *self.times.last().expect("a record has rows")
    }

    /// How the record goes on past its last time.
    pub fn repeat(&self) -> Repeat {
        self.repeat
    }

    /// Half the record's crest-to-trough range, (u_max − u_min)/2 over its rows, m/s.
    pub fn amplitude(&self) -> f64 {
        let hi = self.velocities.iter().cloned().fold(f64::MIN, f64::max);
        let lo = self.velocities.iter().cloned().fold(f64::MAX, f64::min);
        0.5 * (hi - lo)
    }

    /// The spline's mean over the record, m/s: its exact integral over the span, divided by
    /// it.
    pub fn mean(&self) -> f64 {
        let integral: f64 = (0..self.times.len() - 1)
            .map(|i| {
                let h = self.times[i + 1] - self.times[i];
                0.5 * h * (self.velocities[i] + self.velocities[i + 1])
                    - h.powi(3) * (self.curvature[i] + self.curvature[i + 1]) / 24.0
            })
            .sum();
        integral / self.span()
    }

    /// The free stream at time `t` (s), m/s.
    pub fn velocity(&self, t: f64) -> f64 {
        match self.locate(t) {
            Some((i, t)) => {
                let (h, a, b) = self.interval(i, t);
                let (m0, m1) = (self.curvature[i], self.curvature[i + 1]);
                m0 * b.powi(3) / (6.0 * h)
                    + m1 * a.powi(3) / (6.0 * h)
                    + (self.velocities[i] / h - m0 * h / 6.0) * b
                    + (self.velocities[i + 1] / h - m1 * h / 6.0) * a
            }
            None => *self.velocities.last().expect("a record has rows"),
        }
    }

    /// dU∞/dt at time `t` (s), m/s²: the spline's derivative (0 past a once-through record).
    pub fn acceleration(&self, t: f64) -> f64 {
        match self.locate(t) {
            Some((i, t)) => {
                let (h, a, b) = self.interval(i, t);
                let (m0, m1) = (self.curvature[i], self.curvature[i + 1]);
                -m0 * b * b / (2.0 * h) + m1 * a * a / (2.0 * h) + (self.velocities[i + 1] - self.velocities[i]) / h
                    - (m1 - m0) * h / 6.0
            }
            None => 0.0,
        }
    }

    /// The interval `i` holding time `t` (s) and `t` within the record (wrapped into the
    /// period when periodic); `None` past the end of a once-through record.
    fn locate(&self, t: f64) -> Option<(usize, f64)> {
        let span = self.span();
        let t = match self.repeat {
            Repeat::Periodic => t.rem_euclid(span),
            Repeat::Once if t > span => return None,
            Repeat::Once => t.max(0.0),
        };
        let i = self.times.partition_point(|&x| x <= t).clamp(1, self.times.len() - 1) - 1;
        Some((i, t))
    }

    /// Interval `i`'s width h (s) and the distances a = t − t_i and b = t_{i+1} − t of time `t`.
    fn interval(&self, i: usize, t: f64) -> (f64, f64, f64) {
        (
            self.times[i + 1] - self.times[i],
            t - self.times[i],
            self.times[i + 1] - t,
        )
    }
}

/// The natural spline's second derivatives (zero at both ends): the tridiagonal system
/// h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = 6 (s_i − s_{i−1}) of its interior
/// rows, s_i the slope of interval i.
fn natural_curvature(t: &[f64], u: &[f64]) -> Vec<f64> {
    let n = t.len();
    let h: Vec<f64> = (0..n - 1).map(|i| t[i + 1] - t[i]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (u[i + 1] - u[i]) / h[i]).collect();
    let m = n - 2;
    let a: Vec<f64> = (0..m).map(|j| h[j]).collect();
    let b: Vec<f64> = (0..m).map(|j| 2.0 * (h[j] + h[j + 1])).collect();
    let c: Vec<f64> = (0..m).map(|j| h[j + 1]).collect();
    let mut d: Vec<f64> = (0..m).map(|j| 6.0 * (slope[j + 1] - slope[j])).collect();
    crate::tridiagonal::solve(&a, &b, &c, &mut d, &mut vec![0.0; m]);
    let mut curvature = vec![0.0];
    curvature.extend(d);
    curvature.push(0.0);
    curvature
}

/// The periodic spline's second derivatives (M_0 = M_n, the first and last row the same
/// point of the wave): the cyclic system of [`natural_curvature`]'s rows over all n points,
/// solved by the Sherman–Morrison correction of a tridiagonal solve (Press et al., Numerical
/// Recipes, §2.7).
fn periodic_curvature(t: &[f64], u: &[f64]) -> Vec<f64> {
    let n = t.len() - 1;
    let h: Vec<f64> = (0..n).map(|i| t[i + 1] - t[i]).collect();
    let slope: Vec<f64> = (0..n).map(|i| (u[i + 1] - u[i]) / h[i]).collect();
    let before = |i: usize| (i + n - 1) % n;
    let a: Vec<f64> = (0..n).map(|i| h[before(i)]).collect();
    let mut b: Vec<f64> = (0..n).map(|i| 2.0 * (h[before(i)] + h[i])).collect();
    let c: Vec<f64> = h.clone();
    let mut d: Vec<f64> = (0..n).map(|i| 6.0 * (slope[i] - slope[before(i)])).collect();
    // The corners: row 0 reaches M_{n−1} (β), row n−1 reaches M_0 (α), both h_{n−1}.
    let (alpha, beta) = (h[n - 1], h[n - 1]);
    let gamma = -b[0];
    b[0] -= gamma;
    b[n - 1] -= alpha * beta / gamma;
    let mut scratch = vec![0.0; n];
    crate::tridiagonal::solve(&a, &b, &c, &mut d, &mut scratch);
    let mut z = vec![0.0; n];
    z[0] = gamma;
    z[n - 1] = alpha;
    crate::tridiagonal::solve(&a, &b, &c, &mut z, &mut scratch);
    let fact = (d[0] + beta * d[n - 1] / gamma) / (1.0 + z[0] + beta * z[n - 1] / gamma);
    let mut curvature: Vec<f64> = d.iter().zip(&z).map(|(x, z)| x - fact * z).collect();
    curvature.push(curvature[0]);
    curvature
}

#[cfg(test)]
mod tests {
    //! The spline against functions it must reproduce: a sampled sine (periodic, 200 rows: the
    //! spline's O(h⁴) error is 1e-7 of the amplitude, its derivative's O(h³) 1e-5 of U ω), a
    //! cubic through once-through rows (natural ends: exact only away from the ends, checked
    //! at the data), and the checks that refuse a bad record naming its row.

    use super::*;
    use std::f64::consts::PI;

    fn sine(rows: usize, period: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=rows).map(|i| period * i as f64 / rows as f64).collect();
        let u = t.iter().map(|t| (2.0 * PI * t / period).sin()).collect();
        (t, u)
    }

    #[test]
    fn a_periodic_spline_through_a_sampled_sine_is_the_sine() {
        let period = 4.0;
        let (t, u) = sine(200, period);
        let r = Record::new(&t, &u, Repeat::Periodic).unwrap();
        let omega = 2.0 * PI / period;
        for i in 0..997 {
            let t = 3.0 * period * i as f64 / 997.0 - period;
            assert!((r.velocity(t) - (omega * t).sin()).abs() < 1e-7, "u at {t}");
            assert!(
                (r.acceleration(t) - omega * (omega * t).cos()).abs() < 1e-5 * omega,
                "du/dt at {t}"
            );
        }
        assert!(r.mean().abs() < 1e-12, "mean {}", r.mean());
        assert!((r.amplitude() - 1.0).abs() < 1e-12);
        assert_eq!(r.span(), period);
    }

    #[test]
    fn a_once_through_spline_passes_its_rows_and_holds_the_last_velocity_after() {
        let t = [1.0, 1.5, 2.5, 3.0, 4.0];
        let u = [0.0, 0.3, -0.2, 0.1, 0.4];
        let r = Record::new(&t, &u, Repeat::Once).unwrap();
        for (t, u) in t.iter().zip(&u) {
            assert!((r.velocity(t - 1.0) - u).abs() < 1e-12);
        }
        assert_eq!(r.velocity(10.0), 0.4);
        assert_eq!(r.acceleration(10.0), 0.0);
        let h = 1e-6;
        for t in [0.2, 0.9, 1.7, 2.6] {
            let difference = (r.velocity(t + h) - r.velocity(t - h)) / (2.0 * h);
            assert!((difference - r.acceleration(t)).abs() < 1e-6, "{t}");
        }
    }

    #[test]
    fn a_bad_record_is_refused_naming_its_row() {
        let (t, u) = sine(20, 2.0);
        let mut back = t.clone();
        back[7] = back[6];
        assert_eq!(Record::new(&back, &u, Repeat::Periodic).unwrap_err().row(), Some(7));
        let mut nan = u.clone();
        nan[3] = f64::NAN;
        assert_eq!(Record::new(&t, &nan, Repeat::Periodic).unwrap_err().row(), Some(3));
        let moving: Vec<f64> = u.iter().map(|u| u + 0.5).collect();
        assert!(matches!(
            Record::new(&t, &moving, Repeat::Once),
            Err(RecordError::StartsMoving { crossing: Some(_), .. })
        ));
        let open: Vec<f64> = t.iter().map(|t| (PI * t / 2.0 * 1.5).sin()).collect();
        assert!(matches!(
            Record::new(&t, &open, Repeat::Periodic),
            Err(RecordError::NotClosed { .. })
        ));
        let mean: Vec<f64> = t
            .iter()
            .map(|t| (PI * t).sin() + 0.1 * (1.0 - (PI * t).cos()))
            .collect();
        assert!(matches!(
            Record::new(&t, &mean, Repeat::Periodic),
            Err(RecordError::Mean { .. })
        ));
        assert!(matches!(
            Record::new(&t[..3], &u[..3], Repeat::Once),
            Err(RecordError::TooShort(3))
        ));
    }
}
