//! Checks of a sweep before any cell is computed, so that a mistyped axis is one line naming
//! its flag rather than a map of failed cells or a failure after the last one.

use super::{Axis, Sweep, apply_parameter};
use crate::error::{Error, Result};

impl Axis {
    /// Checks that the axis runs upwards: `min < max` when it has more than one value (a
    /// heatmap needs increasing coordinates). `flag` names the axis in the error.
    pub fn check_range(&self, flag: &str) -> Result<()> {
        if self.count > 1 && self.min >= self.max {
            return Err(Error::input(
                flag,
                format!(
                    "{}:{}:{}:{}: min must be below max for {} values (or give count 1)",
                    self.name, self.min, self.max, self.count, self.count
                ),
            ));
        }
        Ok(())
    }
}

impl Sweep {
    /// Checks the sweep before it runs: each axis increasing, two different parameters,
    /// every value accepted by the scenario (at both ends of each axis, with the other axis at
    /// both of its ends; the scenario's checks are bounds, so the values between pass too),
    /// and the Lyapunov settings. `flags` names the two axes in errors (`--x`, `--y`).
    pub fn check(&self, flags: [&str; 2]) -> Result<()> {
        self.x.check_range(flags[0])?;
        self.y.check_range(flags[1])?;
        if self.x.name == self.y.name {
            return Err(Error::input(
                flags[1],
                format!(
                    "varies '{}', as {} does: the two axes need different parameters",
                    self.y.name, flags[0]
                ),
            ));
        }
        let ends = |a: &Axis| [a.min, a.value(a.count - 1)];
        for xv in ends(&self.x) {
            for yv in ends(&self.y) {
                let mut sc = self.base.clone();
                let set = |sc: &mut crate::scenario::Scenario, a: &Axis, v: f64, flag: &str| {
                    apply_parameter(sc, &a.name, v).map_err(|e| Error::input(flag, e))
                };
                set(&mut sc, &self.x, xv, flags[0])?;
                set(&mut sc, &self.y, yv, flags[1])?;
                let valid = sc.validate().and_then(|()| sc.closed_loop(None));
                let sys = valid.map_err(|e| {
                    Error::input(
                        &format!(
                            "{} {} = {xv}, {} {} = {yv}",
                            flags[0], self.x.name, flags[1], self.y.name
                        ),
                        e,
                    )
                })?;
                self.options.check(sys.dim())?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::cell_options;
    use super::*;

    fn sweep(x: &str, y: &str) -> Result<Sweep> {
        Ok(Sweep {
            base: crate::scenario::builtin("lyapunov-sine")?,
            x: Axis::parse(x, "--x")?,
            y: Axis::parse(y, "--y")?,
            options: cell_options(1.0, 0.0, 0.01, 1),
        })
    }

    fn refusal(x: &str, y: &str) -> String {
        sweep(x, y)
            .and_then(|s| s.check(["--x", "--y"]))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_valid_sweep_passes() {
        sweep("amplitude:0:3:4", "angular_frequency:0.5:30:4")
            .unwrap()
            .check(["--x", "--y"])
            .unwrap();
        sweep("amplitude:1:1:1", "angular_frequency:0.5:30:4")
            .unwrap()
            .check(["--x", "--y"])
            .unwrap();
    }

    #[test]
    fn bad_axes_name_their_flag() {
        let e = refusal("amplitude:2:0:8", "angular_frequency:0.5:30:4");
        assert!(
            e.starts_with("--x: amplitude:2:0:8: min must be below max"),
            "{e}"
        );
        let e = refusal("amplitude:0:2:8", "amplitude:0:1:3");
        assert!(e.starts_with("--y: varies 'amplitude', as --x does"), "{e}");
        let e = refusal("arm_mass:-1:0.2:4", "angular_frequency:0.5:30:4");
        assert!(
            e.starts_with("--x arm_mass = -1, --y angular_frequency = 0.5: links[0].body.mass"),
            "{e}"
        );
        let e = refusal("amplitude:0:2:8", "wall_stiffness:-5:10:3");
        assert!(e.starts_with("--y: wall_stiffness"), "{e}");
    }
}
