//! The `[rotors]` table of model files.

use super::{Aero, DEFAULT_W_MAX, PAPER_ARM_LENGTH, PAPER_K_Q, PAPER_K_T, Rotor, RotorSet, Spin};
use crate::error::{Error, Result};
use crate::model::FieldDoc;
use serde::{Deserialize, Serialize};

/// One rotor of a `layout = "custom"` set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorEntry {
    /// Position in the body frame (m).
    pub position: [f64; 3],
    /// Thrust axis in the body frame (default +z).
    #[serde(default = "up")]
    pub axis: [f64; 3],
    /// Propeller spin about its thrust axis: "cw" or "ccw".
    pub spin: String,
}

fn up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// The `[rotors]` table: a layout, thrust and torque constants (directly, or through the
/// paper's aerodynamic formula), speed limit and optional motor lag.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorsSpec {
    /// "quad-plus" (paper eq. 4, default), "quad-x", "hexa", "hexa-tilted" or "custom".
    pub layout: Option<String>,
    /// Centre to rotor axis L (m), for the symmetric layouts.
    pub arm_length: Option<f64>,
    /// Tilt of each rotor about its arm (rad), alternating ±, for "hexa-tilted".
    pub tilt: Option<f64>,
    /// Thrust constant k_T (N·s²): F = k_T w².
    pub k_t: Option<f64>,
    /// Torque constant k_Q (N·m·s²): Q = k_Q w².
    pub k_q: Option<f64>,
    /// Air density ρ (kg/m³), with radius, c_t, c_q instead of k_t, k_q.
    pub rho: Option<f64>,
    /// Rotor radius R_q (m).
    pub radius: Option<f64>,
    /// Thrust coefficient C_T of the paper's formula.
    pub c_t: Option<f64>,
    /// Torque coefficient C_Q of the paper's formula.
    pub c_q: Option<f64>,
    /// Rotor speed limit (rad/s).
    pub w_max: Option<f64>,
    /// First-order motor time constant (s); absent: no motor lag.
    pub motor_time_constant: Option<f64>,
    /// Rotors of a custom layout.
    pub rotor: Option<Vec<RotorEntry>>,
}

impl RotorsSpec {
    /// Builds the rotor set; errors name the field (prefixed `rotors.`).
    pub fn to_rotor_set(&self) -> Result<RotorSet> {
        let pre = |e: Error| match e {
            e @ Error::Input { .. } => Error::input_line(format!("rotors.{e}")),
            e => e,
        };
        // the radius alone is the rotor disc's size (collision checks), not the formula's
        let aero = [self.rho, self.c_t, self.c_q];
        let (k_t, k_q) = if aero.iter().any(|v| v.is_some()) {
            if self.k_t.is_some() || self.k_q.is_some() {
                return Err(Error::input(
                    "rotors",
                    "give either k_t and k_q, or rho, radius, c_t and c_q, not both",
                ));
            }
            let get = |v: Option<f64>, name: &str| {
                v.ok_or_else(|| {
                    Error::input(
                        &format!("rotors.{name}"),
                        "missing (the aerodynamic formula needs rho, radius, c_t and c_q)",
                    )
                })
            };
            let a = Aero {
                rho: get(self.rho, "rho")?,
                radius: get(self.radius, "radius")?,
                c_t: get(self.c_t, "c_t")?,
                c_q: get(self.c_q, "c_q")?,
            };
            a.validate().map_err(pre)?;
            (a.k_t(), a.k_q())
        } else {
            (self.k_t.unwrap_or(PAPER_K_T), self.k_q.unwrap_or(PAPER_K_Q))
        };
        let w_max = self.w_max.unwrap_or(DEFAULT_W_MAX);
        let l = self.arm_length.unwrap_or(PAPER_ARM_LENGTH);
        let layout = self.layout.as_deref().unwrap_or("quad-plus");
        if layout != "custom" && self.rotor.is_some() {
            return Err(Error::input(
                "rotors.rotor",
                "individual rotors need layout = \"custom\"",
            ));
        }
        if layout != "hexa-tilted" && self.tilt.is_some() {
            return Err(Error::input(
                "rotors.tilt",
                "a tilt needs layout = \"hexa-tilted\"",
            ));
        }
        let set = match layout {
            "quad-plus" => RotorSet::paper_quad_plus(l, k_t, k_q, w_max),
            "quad-x" => RotorSet::quad_x(l, k_t, k_q, w_max),
            "hexa" => RotorSet::hexa(l, k_t, k_q, w_max),
            "hexa-tilted" => {
                let tilt = self.tilt.ok_or_else(|| {
                    Error::input("rotors.tilt", "layout = \"hexa-tilted\" needs a tilt (rad)")
                })?;
                RotorSet::hexa_tilted(l, tilt, k_t, k_q, w_max)
            }
            "custom" => {
                let list = self.rotor.as_ref().ok_or_else(|| {
                    Error::input(
                        "rotors.rotor",
                        "layout = \"custom\" needs [[rotors.rotor]] entries",
                    )
                })?;
                let mut rotors = Vec::new();
                for (i, r) in list.iter().enumerate() {
                    let spin = match r.spin.as_str() {
                        "cw" => Spin::Cw,
                        "ccw" => Spin::Ccw,
                        s => {
                            return Err(Error::input(
                                &format!("rotors.rotor[{i}].spin"),
                                format!("must be \"cw\" or \"ccw\" (got \"{s}\")"),
                            ));
                        }
                    };
                    rotors.push(Rotor {
                        position: r.position,
                        axis: r.axis,
                        spin,
                    });
                }
                RotorSet::new(rotors, k_t, k_q, w_max, None)
            }
            other => {
                return Err(Error::input(
                    "rotors.layout",
                    format!(
                        "unknown layout \"{other}\" (quad-plus, quad-x, hexa, hexa-tilted, custom)"
                    ),
                ));
            }
        }
        .map_err(pre)?;
        set.with_motor_lag(self.motor_time_constant).map_err(pre)
    }

    /// Parses a `[rotors]` table given as a TOML value (absent: the paper's rotors).
    pub fn from_value(v: Option<toml::Value>) -> Result<Self> {
        match v {
            None => Ok(Self::default()),
            Some(v) => v.try_into().map_err(|e: toml::de::Error| {
                Error::input_line(format!("rotors: {}", e.message()))
            }),
        }
    }
}

/// The comment on every field of the `[rotors]` table (paths relative to the table).
pub const ROTORS_DOCS: &[FieldDoc] = &[
    FieldDoc::new(
        "layout",
        "quad-plus (paper: 1 at +x, 2 at +y, 3 at -x, 4 at -y), quad-x, hexa, hexa-tilted, custom",
    ),
    FieldDoc::new("arm_length", "centre to rotor axis L (m)"),
    FieldDoc::new(
        "tilt",
        "hexa-tilted: rotor i tilted about its arm by +tilt (odd i) or -tilt (even i), rad",
    ),
    FieldDoc::new("k_t", "thrust constant (N s²)").above(
        "Table 1's C_T and C_Q are used directly as k_t and k_q: the paper's formula\n\
         F = ½ ρ A C_T R_q² w² read literally needs ~7,000 rad/s to hover. To use that formula\n\
         instead, replace k_t and k_q by rho, radius, c_t and c_q.",
    ),
    FieldDoc::new("k_q", "reaction-torque constant (N m s²)"),
    FieldDoc::new(
        "rho",
        "air density (kg/m³), with radius, c_t, c_q instead of k_t, k_q",
    ),
    FieldDoc::new("radius", "rotor radius R_q (m)"),
    FieldDoc::new("c_t", "thrust coefficient C_T of the paper's formula"),
    FieldDoc::new("c_q", "torque coefficient C_Q of the paper's formula"),
    FieldDoc::new(
        "w_max",
        "rotor speed limit (rad/s); forces are clamped to [0, k_t w_max²]",
    ),
    FieldDoc::new(
        "motor_time_constant",
        "first-order motor lag (s); absent = none",
    )
    .absent("0.02"),
    FieldDoc::section("rotor", "").absent(
        "For layout = \"custom\", list every rotor:\n\
         [[{path}]]\n\
         position = [0.225, 0.0, 0.0]   # body frame (m)\n\
         axis = [0.0, 0.0, 1.0]         # thrust direction (body)\n\
         spin = \"cw\"                    # propeller spin about its axis: cw or ccw",
    ),
    FieldDoc::new("rotor.position", "body frame (m)"),
    FieldDoc::new("rotor.axis", "thrust direction (body)"),
    FieldDoc::new("rotor.spin", "propeller spin about its axis: cw or ccw"),
];

impl RotorsSpec {
    /// The spec of an existing rotor set: `layout = "custom"` with every rotor listed (the
    /// paper's default set is written as `quad-plus`).
    pub fn from_rotor_set(r: &RotorSet) -> Self {
        let base = Self {
            k_t: Some(r.k_t()),
            k_q: Some(r.k_q()),
            w_max: Some(r.w_max()),
            motor_time_constant: r.motor_time_constant(),
            ..Self::default()
        };
        if r.with_motor_lag(None).ok().as_ref() == Some(&RotorSet::paper_default()) {
            return Self {
                layout: Some("quad-plus".into()),
                arm_length: Some(PAPER_ARM_LENGTH),
                ..base
            };
        }
        let rotor = r
            .rotors()
            .iter()
            .map(|x| RotorEntry {
                position: x.position,
                axis: x.axis,
                spin: match x.spin {
                    Spin::Cw => "cw".into(),
                    Spin::Ccw => "ccw".into(),
                },
            })
            .collect();
        Self {
            layout: Some("custom".into()),
            rotor: Some(rotor),
            ..base
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_table_gives_the_paper_rotors() {
        let v = toml::Value::try_from(RotorsSpec::from_rotor_set(&RotorSet::paper_default()));
        let spec = RotorsSpec::from_value(Some(v.unwrap())).unwrap();
        assert_eq!(spec.to_rotor_set().unwrap(), RotorSet::paper_default());
    }

    #[test]
    fn bad_rotor_values_name_the_field() {
        let spec = RotorsSpec {
            w_max: Some(-1.0),
            ..Default::default()
        };
        assert!(
            spec.to_rotor_set()
                .unwrap_err()
                .to_string()
                .starts_with("rotors.w_max")
        );
        let spec = RotorsSpec {
            layout: Some("tri".into()),
            ..Default::default()
        };
        assert!(
            spec.to_rotor_set()
                .unwrap_err()
                .to_string()
                .starts_with("rotors.layout")
        );
        let spec = RotorsSpec {
            rho: Some(1.2),
            ..Default::default()
        };
        assert!(
            spec.to_rotor_set()
                .unwrap_err()
                .to_string()
                .starts_with("rotors.radius")
        );
    }
}
