//! Controller gains and their defaults (checked by an independent implementation:
//! every scenario settles within 20 s).

use serde::{Deserialize, Serialize};

/// Proportional, integral and derivative gains of one loop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pid {
    /// Proportional gain K_p.
    pub kp: f64,
    /// Integral gain K_i.
    pub ki: f64,
    /// Derivative gain K_d.
    pub kd: f64,
}

impl Pid {
    /// A PID gain triple.
    pub const fn new(kp: f64, ki: f64, kd: f64) -> Self {
        Self { kp, ki, kd }
    }
}

/// The impedance model `M_d c'' + B_d c' + K_d c = E` of paper eqs. (17)–(21).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceGains {
    /// Desired inertia M_d.
    pub m_d: f64,
    /// Desired damping B_d.
    pub b_d: f64,
    /// Desired stiffness K_d.
    pub k_d: f64,
}

/// The joint-loop gains: one triple for every joint, or one per joint (in the model's joint
/// order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum JointGains {
    /// The same gains for every joint.
    All(Pid),
    /// One triple per joint.
    Each(Vec<Pid>),
    /// `"tip-rule"`: per-joint gains scaled to the lever each joint moves the tip with,
    /// resolved when the closed loop is assembled.
    TipRule(GainRule),
}

/// A named rule for joint gains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum GainRule {
    /// The tip rule.
    #[serde(rename = "tip-rule")]
    TipRule,
}

/// Resolved joint gains: one PID triple per joint, as the joint loops use them. Made only by
/// [`JointGains::resolve`], so a rule such as the tip rule is always applied before a
/// right-hand side sees the gains.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPids(Vec<Pid>);

impl JointPids {
    /// The gains of joint `k`.
    pub fn of(&self, k: usize) -> Pid {
        self.0[k]
    }
    /// All triples, joint by joint.
    pub fn as_slice(&self) -> &[Pid] {
        &self.0
    }
}

impl JointGains {
    /// One triple per joint for `n_joints` joints: a single triple repeated, the list as
    /// given (its length checked by [`JointGains::validate_len`]), or the rule's gains from
    /// `tip_rule`.
    pub fn resolve(&self, n_joints: usize, tip_rule: impl FnOnce() -> Vec<Pid>) -> JointPids {
        JointPids(match self {
            JointGains::All(p) => vec![*p; n_joints],
            JointGains::Each(v) => v.clone(),
            JointGains::TipRule(_) => tip_rule(),
        })
    }

    /// Sets one gain of every joint with `f`.
    pub fn for_each(&mut self, mut f: impl FnMut(&mut Pid)) {
        match self {
            JointGains::All(p) => f(p),
            JointGains::Each(v) => v.iter_mut().for_each(f),
            JointGains::TipRule(_) => {}
        }
    }

    /// Checks a per-joint list has one triple per joint.
    pub fn validate_len(&self, n_joints: usize) -> crate::error::Result<()> {
        match self {
            JointGains::Each(v) if v.len() != n_joints => Err(crate::error::Error::input(
                "gains.joint",
                format!(
                    "needs one gain triple per joint ({n_joints} joints, {} triples) or a single triple",
                    v.len()
                ),
            )),
            _ => Ok(()),
        }
    }

    fn triples(&self) -> &[Pid] {
        match self {
            JointGains::All(p) => std::slice::from_ref(p),
            JointGains::Each(v) => v,
            JointGains::TipRule(_) => &[],
        }
    }
}

/// All loop gains of the controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// Position loop, world x and y.
    pub position_xy: Pid,
    /// Position loop, height z.
    pub position_z: Pid,
    /// Attitude loop, roll φ, pitch θ and yaw ψ.
    pub attitude: [Pid; 3],
    /// Joint loop, paper eq. (22), per joint.
    pub joint: JointGains,
    /// Impedance filter, paper eqs. (17)–(21).
    pub impedance: ImpedanceGains,
}

impl Default for Gains {
    fn default() -> Self {
        let att = Pid::new(200.0, 100.0, 21.6);
        Self {
            position_xy: Pid::new(6.25, 1.5, 4.5),
            position_z: Pid::new(9.0, 3.0, 6.0),
            attitude: [att; 3],
            joint: JointGains::All(Pid::new(2.14, 5.0, 0.154)),
            impedance: ImpedanceGains {
                m_d: 1.0,
                b_d: 50.0,
                k_d: 625.0,
            },
        }
    }
}

impl Gains {
    /// The default gains: the paper's, with the joint gains by the tip rule under CLIK
    /// (`clik`), whose arms the paper's one-joint gains do not fit.
    pub fn defaults_for(clik: bool) -> Self {
        let mut gains = Self::default();
        if clik {
            gains.joint = JointGains::TipRule(GainRule::TipRule);
        }
        gains
    }

    /// The position-loop gains of world axis `j` (0 = x, 1 = y, 2 = z).
    pub fn position(&self, j: usize) -> Pid {
        if j == 2 {
            self.position_z
        } else {
            self.position_xy
        }
    }

    /// Checks every gain is finite and non-negative and `M_d > 0`; the error names the field.
    pub fn validate(&self) -> crate::error::Result<()> {
        let mut all: Vec<(String, f64)> = Vec::new();
        let mut pid = |name: &str, p: &Pid| {
            all.push((format!("{name}.kp"), p.kp));
            all.push((format!("{name}.ki"), p.ki));
            all.push((format!("{name}.kd"), p.kd));
        };
        pid("gains.position_xy", &self.position_xy);
        pid("gains.position_z", &self.position_z);
        for (k, p) in self.attitude.iter().enumerate() {
            pid(&format!("gains.attitude[{k}]"), p);
        }
        for (k, p) in self.joint.triples().iter().enumerate() {
            match self.joint {
                JointGains::All(_) => pid("gains.joint", p),
                _ => pid(&format!("gains.joint[{k}]"), p),
            }
        }
        all.push(("gains.impedance.m_d".into(), self.impedance.m_d));
        all.push(("gains.impedance.b_d".into(), self.impedance.b_d));
        all.push(("gains.impedance.k_d".into(), self.impedance.k_d));
        for (name, v) in all {
            if !v.is_finite() || v < 0.0 {
                return Err(crate::error::Error::input(
                    &name,
                    format!("must be finite and non-negative (got {v})"),
                ));
            }
        }
        if self.impedance.m_d <= 0.0 {
            return Err(crate::error::Error::input(
                "gains.impedance.m_d",
                "must be positive",
            ));
        }
        Ok(())
    }
}
