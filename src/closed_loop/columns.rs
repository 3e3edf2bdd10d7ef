//! The columns of a run's time series (`timeseries.csv`): names and row values defined
//! together, column by column, so they cannot drift apart.
//!
//! `t`, the plant state (paper eq. 8), the position and attitude references, U1–U4, per rotor
//! (1-based, any number of rotors) the thrust `thrust_<i>` and the speed `w_<i>`, then per joint the reference and the controller torque (`a_ref`, `joint_torque`
//! for the paper's one-joint arm; `q_ref_<joint>`, `tau_<joint>` for several joints), the tip
//! along world x from the position reference (reference x_r, desired x_d, actual) and the
//! contact force. Arms with several joints or closed-loop inverse kinematics add the tip along
//! y and z, the friction force and the force integral.

use super::{ClosedLoop, JointReferenceMode, Signals};

/// A column's name, built only when the names are asked for.
enum Label {
    Fixed(&'static str),
    Plant(usize),
    Thrust(usize),
    Rotor(usize),
    Joint(usize, &'static str, &'static str),
}

impl ClosedLoop {
    /// Whether the time series carries the 3-D tip and force columns.
    fn spatial_columns(&self) -> bool {
        self.plant.model().n_joints() > 1
            || matches!(
                self.controller.options().joint_reference,
                JointReferenceMode::Clik
            )
    }

    /// Visits every column: its label and its value at `(t, y)` with the signals `s` of the
    /// right-hand side evaluated there.
    fn visit_columns(&self, t: f64, y: &[f64], s: &Signals, mut out: impl FnMut(Label, f64)) {
        use Label::{Fixed, Joint, Plant, Rotor, Thrust};
        out(Fixed("t"), t);
        for (k, v) in y[..self.layout().n_plant].iter().enumerate() {
            out(Plant(k), *v);
        }
        for (name, v) in ["x_ref", "y_ref", "z_ref"].iter().zip(s.position_ref) {
            out(Fixed(name), v);
        }
        for (name, v) in ["phi_ref", "theta_ref", "psi_ref"]
            .iter()
            .zip(s.attitude_ref)
        {
            out(Fixed(name), v);
        }
        for (name, v) in ["U1", "U2", "U3", "U4"].iter().zip(s.u()) {
            out(Fixed(name), v);
        }
        let n_rotors = self.plant.rotors().len();
        for (k, f) in s.rotor_forces[..n_rotors].iter().enumerate() {
            out(Thrust(k), *f);
        }
        for (k, w) in s.rotor_speeds()[..n_rotors].iter().enumerate() {
            out(Rotor(k), *w);
        }
        for (k, v) in s.joint_ref.iter().enumerate() {
            out(Joint(k, "a_ref", "q_ref"), *v);
        }
        out(Fixed("tip_x_ref"), s.tip_ref[0]);
        out(Fixed("tip_x_des"), s.tip_desired[0]);
        out(Fixed("tip_x"), s.tip[0]);
        out(Fixed("contact_force"), s.contact_force);
        for (k, v) in s.joint_torque.iter().enumerate() {
            out(Joint(k, "joint_torque", "tau"), *v);
        }
        if self.spatial_columns() {
            out(Fixed("tip_y_ref"), s.tip_ref[1]);
            out(Fixed("tip_y_des"), s.tip_desired[1]);
            out(Fixed("tip_y"), s.tip[1]);
            out(Fixed("tip_z_ref"), s.tip_ref[2]);
            out(Fixed("tip_z_des"), s.tip_desired[2]);
            out(Fixed("tip_z"), s.tip[2]);
            out(Fixed("friction_force"), s.friction_force);
            out(Fixed("force_integral"), s.force_integral);
        }
    }

    /// The column names of the time series.
    pub fn output_columns(&self) -> Vec<String> {
        let plant = self.plant.model().state_names();
        let mut names = Vec::new();
        let dummy = vec![0.0; self.layout().n_plant];
        let s = Signals::new(self.layout().n_joints);
        self.visit_columns(0.0, &dummy, &s, |label, _| {
            names.push(match label {
                Label::Fixed(n) => n.to_string(),
                Label::Plant(k) => plant[k].clone(),
                Label::Thrust(k) => format!("thrust_{}", k + 1),
                Label::Rotor(k) => format!("w_{}", k + 1),
                Label::Joint(k, paper, prefix) => self.plant.model().joint_label(k, paper, prefix),
            })
        });
        names
    }

    /// One row of the time series at `(t, y)` into `row` (cleared first), with the signals
    /// `s` of [`ClosedLoop::rhs`] evaluated there.
    pub fn output_row(&self, t: f64, y: &[f64], s: &Signals, row: &mut Vec<f64>) {
        row.clear();
        self.visit_columns(t, y, s, |_, v| row.push(v));
    }
}
