//! Event location on the dense output (Hairer I, Sec. II.6, "Event location"; the
//! root finder is the Illinois variant of regula falsi, Dowell & Jarratt 1971).
//!
//! An event is a scalar function `g(t, y)`. After each accepted step `t_old -> t_new` the
//! solver compares the sign of `g` at both ends; a change in the event's [`Direction`]
//! (along the direction of integration) means a crossing, which is then located on the
//! interpolant `u(t)` by bracketing `g(t, u(t))` to a time tolerance of
//! [`EVENT_TIME_RTOL`] `* max(|t_old|, |t_new|, |t_new - t_old|)`. The located time is the
//! bracket end on the *new* side of the crossing (where `g` already has the sign it has
//! after the crossing, or is zero), so restarting there does not see the same crossing again;
//! a time within the tolerance of the step end is put at the step end. Every event located
//! no later than the earliest one plus the tolerance fires together with it.
//!
//! No re-trigger: `g` exactly zero counts as neither sign before a crossing, so an event
//! whose `g` is zero at the start does not fire when `g` leaves zero; and in the first step
//! after the start of integration or a restart, a crossing located within twice the time
//! tolerance of the start point is taken to be the one already at the start (g numerically
//! zero there with the "wrong" sign) and ignored.

/// Relative time tolerance of event location.
pub const EVENT_TIME_RTOL: f64 = 1e-12;

/// Largest number of root-finder iterations (a safeguard: with the bisection fallback
/// ~60 iterations suffice for any bracket of double-precision times).
const MAX_ROOT_ITERATIONS: usize = 200;

/// Which sign changes of `g` (along the direction of integration) trigger an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// `g` goes from negative to zero or positive.
    Rising,
    /// `g` goes from positive to zero or negative.
    Falling,
    /// Either.
    Either,
}

/// What happens when an event fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventAction {
    /// Return from `integrate` with the state at the event.
    Stop,
    /// Cut the step at the event, hand that partial step to the observer, record the event
    /// in [`Outcome::fired`](super::Outcome::fired), re-evaluate the right-hand side at the
    /// event state (no FSAL across the event, so a right-hand side that switches there is
    /// handled correctly) and go on.
    Restart,
}

/// A boxed event function `g(t, y)`.
pub type EventFn<'a> = Box<dyn FnMut(f64, &[f64]) -> f64 + 'a>;

/// An event function with its direction and action.
pub struct Event<'a> {
    /// The event function `g(t, y)`; a crossing of zero is an event. Must return finite values.
    pub g: EventFn<'a>,
    /// Which crossings count.
    pub direction: Direction,
    /// What to do at a crossing.
    pub action: EventAction,
}

impl<'a> Event<'a> {
    /// An event from a closure.
    pub fn new(
        g: impl FnMut(f64, &[f64]) -> f64 + 'a,
        direction: Direction,
        action: EventAction,
    ) -> Self {
        Event {
            g: Box::new(g),
            direction,
            action,
        }
    }
}

impl std::fmt::Debug for Event<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Event")
            .field("direction", &self.direction)
            .field("action", &self.action)
            .finish_non_exhaustive()
    }
}

/// Whether `g` going from `before` to `after` is a crossing in direction `d`.
pub(crate) fn crosses(d: Direction, before: f64, after: f64) -> bool {
    let rising = before < 0.0 && after >= 0.0;
    let falling = before > 0.0 && after <= 0.0;
    match d {
        Direction::Rising => rising,
        Direction::Falling => falling,
        Direction::Either => rising || falling,
    }
}

/// The time tolerance of event location for a step `t_old -> t_new`.
pub(crate) fn time_tolerance(t_old: f64, t_new: f64) -> f64 {
    EVENT_TIME_RTOL * t_old.abs().max(t_new.abs()).max((t_new - t_old).abs())
}

/// Locates a sign change of `g` between `a` (where `g = ga`, strictly of the "before" sign)
/// and `b` (where `g = gb`, of the other sign or zero) by the Illinois method with a
/// bisection fallback, to `|b - a| <= tol`. Returns the final `b` (the "after" side), or
/// `Err(t)` if `g` returned a non-finite value at `t`. Works for `a > b` too.
pub(crate) fn locate_root(
    mut a: f64,
    mut ga: f64,
    mut b: f64,
    mut gb: f64,
    tol: f64,
    mut g: impl FnMut(f64) -> f64,
) -> Result<f64, f64> {
    let before = ga.signum();
    // +1: the last iterate replaced `a`, -1: it replaced `b`.
    let mut side = 0i8;
    let mut bisect = false;
    for _ in 0..MAX_ROOT_ITERATIONS {
        let width = (b - a).abs();
        if width <= tol {
            break;
        }
        let secant = (a * gb - b * ga) / (gb - ga);
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let c = if bisect || !(secant > lo && secant < hi) {
            0.5 * (a + b)
        } else {
            secant
        };
        if c == a || c == b {
            // No representable point strictly inside: the bracket is as small as it gets.
            break;
        }
        let gc = g(c);
        if !gc.is_finite() {
            return Err(c);
        }
        if gc * before > 0.0 {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        } else {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        }
        // Force a bisection when an iteration did not at least halve the bracket.
        bisect = (b - a).abs() > 0.5 * width;
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_directions() {
        assert!(crosses(Direction::Rising, -1.0, 1.0));
        assert!(crosses(Direction::Rising, -1.0, 0.0));
        assert!(!crosses(Direction::Rising, 0.0, 1.0));
        assert!(!crosses(Direction::Rising, 1.0, -1.0));
        assert!(crosses(Direction::Falling, 1.0, -1.0));
        assert!(!crosses(Direction::Falling, -1.0, 1.0));
        assert!(crosses(Direction::Either, 1.0, -1.0) && crosses(Direction::Either, -1.0, 1.0));
        assert!(!crosses(Direction::Either, 0.0, 0.0));
    }

    #[test]
    fn illinois_finds_roots_of_nonlinear_functions() {
        let mut calls = 0;
        let r = locate_root(0.0, -1.0, 2.0, 3.0, 1e-13, |t| {
            calls += 1;
            t * t * t - 1.0
        })
        .unwrap();
        assert!((r - 1.0).abs() < 2e-13 && r >= 1.0, "{r}");
        assert!(calls < 40, "{calls}");
        // Backwards bracket, falling function; the result lies on the "after" side.
        let r = locate_root(3.0, 1.0, 0.0, -1.0, 1e-12, |t| (t - 1.3).tanh()).unwrap();
        assert!((r - 1.3).abs() < 1e-12 && r <= 1.3, "{r}");
        // A function that is flat on one side (worst case for regula falsi).
        let r = locate_root(0.0, -1.0, 1.0, 1.0, 1e-13, |t| {
            if t < 0.7 {
                -1.0
            } else {
                (t - 0.7) * 1e-9 + 1e-300
            }
        })
        .unwrap();
        assert!((r - 0.7).abs() < 1e-13, "{r}");
        assert_eq!(
            locate_root(0.0, -1.0, 1.0, 1.0, 1e-13, |_| f64::NAN),
            Err(0.5)
        );
    }
}
