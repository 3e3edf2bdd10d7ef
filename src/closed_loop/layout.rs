//! The closed-loop state vector's layout and names.

/// Offsets of the blocks of the closed-loop state (SPEC §4.8).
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
    /// Offset of the rotor speeds (motor lag on), `n_rotor_states` entries.
    pub rotor_speeds: usize,
    /// Number of rotor-speed states (0 without motor lag).
    pub n_rotor_states: usize,
    /// Total length.
    pub len: usize,
}

impl StateLayout {
    /// The layout for `n_joints` joints and `n_rotor_states` motor-lag states.
    pub fn new(n_joints: usize, n_rotor_states: usize) -> Self {
        let n_plant = 2 * (6 + n_joints);
        let int_position = n_plant;
        let int_attitude = n_plant + 3;
        let int_joint = n_plant + 6;
        let impedance = int_joint + n_joints;
        let rotor_speeds = impedance + 2;
        Self {
            n_joints,
            n_plant,
            int_position,
            int_attitude,
            int_joint,
            impedance,
            rotor_speeds,
            n_rotor_states,
            len: rotor_speeds + n_rotor_states,
        }
    }

    /// Names of all entries, given the plant's (from [`crate::model::Model::state_names`]).
    pub fn names(&self, plant: &[String]) -> Vec<String> {
        let mut v: Vec<String> = plant.to_vec();
        for s in ["int_x", "int_y", "int_z", "int_phi", "int_theta", "int_psi"] {
            v.push(s.into());
        }
        for k in 0..self.n_joints {
            v.push(if self.n_joints == 1 {
                "int_a".into()
            } else {
                format!("int_a{}", k + 1)
            });
        }
        v.push("c".into());
        v.push("c_dot".into());
        for k in 0..self.n_rotor_states {
            v.push(format!("w{}", k + 1));
        }
        v
    }
}
