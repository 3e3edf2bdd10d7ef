//! The closed-loop state vector's layout and names.

use crate::model::Model;

/// Which optional controller states a closed loop carries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OptionalStates {
    /// The force integral z_f (force control with integral action).
    pub force_integral: bool,
    /// The joint references q_d driven by closed-loop inverse kinematics (one per joint).
    pub joint_references: bool,
    /// The contact-presence filter w_c (the desired-force feed-forward at the joints).
    pub contact_presence: bool,
    /// The approach offset s_a of force tracking's approach mode.
    pub approach: bool,
}

/// Offsets of the blocks of the closed-loop state. In order: the plant state of paper eq. (8);
/// the integrals of the position errors (x, y, z), of the attitude errors (φ, θ, ψ) and of the
/// joint errors (one per joint); the impedance filter (c, ċ); then, when present, the force
/// integral z_f, the CLIK joint references q_d (one per joint), the contact-presence filter
/// w_c, the approach offset s_a, and the rotor speeds (motor lag on). The paper's arm has 23 states.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateLayout {
    /// Number of joints n.
    pub n_joints: usize,
    /// Plant state length 2 (6 + n) (paper eq. 8), at offset 0.
    pub n_plant: usize,
    /// Offset of ∫e_x, ∫e_y, ∫e_z.
    pub int_position: usize,
    /// Offset of ∫e_φ, ∫e_θ, ∫e_ψ.
    pub int_attitude: usize,
    /// Offset of the joint-error integrals (n entries).
    pub int_joint: usize,
    /// Offset of the impedance filter state (c, ċ).
    pub impedance: usize,
    /// Offset of the force integral z_f, if any.
    pub force_integral: Option<usize>,
    /// Offset of the CLIK joint references q_d (n entries), if any.
    pub joint_references: Option<usize>,
    /// Offset of the contact-presence filter w_c, if any.
    pub contact_presence: Option<usize>,
    /// Offset of the approach offset s_a, if any.
    pub approach: Option<usize>,
    /// Offset of the rotor speeds (motor lag on), `n_rotor_states` entries.
    pub rotor_speeds: usize,
    /// Number of rotor-speed states (0 without motor lag).
    pub n_rotor_states: usize,
    /// Total length.
    pub len: usize,
}

impl StateLayout {
    /// The layout for `n_joints` joints, the optional controller states `extra` and
    /// `n_rotor_states` motor-lag states.
    pub fn new(n_joints: usize, extra: OptionalStates, n_rotor_states: usize) -> Self {
        let n_plant = 2 * (6 + n_joints);
        let int_joint = n_plant + 6;
        let impedance = int_joint + n_joints;
        let mut next = impedance + 2;
        let mut block = |present: bool, len: usize| {
            present.then(|| {
                next += len;
                next - len
            })
        };
        let force_integral = block(extra.force_integral, 1);
        let joint_references = block(extra.joint_references, n_joints);
        let contact_presence = block(extra.contact_presence, 1);
        let approach = block(extra.approach, 1);
        Self {
            n_joints,
            n_plant,
            int_position: n_plant,
            int_attitude: n_plant + 3,
            int_joint,
            impedance,
            force_integral,
            joint_references,
            contact_presence,
            approach,
            rotor_speeds: next,
            n_rotor_states,
            len: next + n_rotor_states,
        }
    }

    /// Names of all entries for `model` (joint entries by [`Model::joint_label`]).
    pub fn names(&self, model: &Model) -> Vec<String> {
        let mut v = model.state_names();
        for s in ["int_x", "int_y", "int_z", "int_phi", "int_theta", "int_psi"] {
            v.push(s.into());
        }
        v.extend((0..self.n_joints).map(|k| model.joint_label(k, "int_a", "int")));
        v.push("c".into());
        v.push("c_dot".into());
        if self.force_integral.is_some() {
            v.push("z_f".into());
        }
        if self.joint_references.is_some() {
            v.extend((0..self.n_joints).map(|k| model.joint_label(k, "a_d", "q_d")));
        }
        if self.contact_presence.is_some() {
            v.push("w_c".into());
        }
        if self.approach.is_some() {
            v.push("s_approach".into());
        }
        for k in 0..self.n_rotor_states {
            v.push(format!("w_{}", k + 1));
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Offsets follow one another without gaps, and the names match the length.
    #[test]
    fn blocks_are_contiguous_and_named() {
        let m = Model::paper();
        let plain = StateLayout::new(1, OptionalStates::default(), 0);
        assert_eq!(plain.len, 23);
        assert_eq!(plain.names(&m).len(), 23);
        let all = OptionalStates {
            force_integral: true,
            joint_references: true,
            contact_presence: true,
            approach: false,
        };
        let l = StateLayout::new(1, all, 4);
        assert_eq!(l.force_integral, Some(23));
        assert_eq!(l.joint_references, Some(24));
        assert_eq!(l.contact_presence, Some(25));
        assert_eq!((l.rotor_speeds, l.len), (26, 30));
        let names = l.names(&m);
        assert_eq!(names.len(), l.len);
        assert_eq!(&names[20..26], ["int_a", "c", "c_dot", "z_f", "a_d", "w_c"]);
    }
}
