//! The interactive report of a simulation (`report.html`): the run's figures as interactive
//! plots, a 3-D animation of the vehicle and its arm, and the summary beside the values the
//! equations predict.
//!
//! The animation's geometry comes from the model: for every displayed sample the forward
//! kinematics place each body's joint, the named frames (the tip) and, for a last link with
//! no frame, its centre of mass; the page draws a link from each body's joint to its
//! children's joints and frames. Any arm a model file or URDF describes animates this way.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::outputs::FigureSpec;
use super::{Scenario, Summary, TimeSeries};
use crate::dynamics::{
    Workspace, body_origin_in_base, body_rotation_to_base, joint_transforms, vehicle_rotation,
};
use crate::environment::{Shape, Surface};
use crate::error::Result;
use crate::output::report::{Page, PageKind, decimation, display_values, write_report};
use crate::spatial::{Mat3, Vec3};

/// Most samples a report shows: 100 Hz over a 20-s run.
pub const REPORT_SAMPLES: usize = 2001;

/// One plot of the page: a panel of a figure.
#[derive(Serialize)]
struct PlotData {
    title: String,
    y_label: String,
    series: Vec<SeriesData>,
}

/// One curve of a plot, by column.
#[derive(Serialize)]
struct SeriesData {
    label: String,
    column: String,
    dashed: bool,
}

/// The wall as the page draws it.
#[derive(Serialize)]
struct WallData {
    point: [f64; 3],
    normal: [f64; 3],
}

/// A surface as the page draws it: its kind and the geometry of that kind.
#[derive(Serialize)]
struct SurfaceData {
    kind: &'static str,
    point: [f64; 3],
    /// Plane: the normal; cylinder: the axis.
    direction: [f64; 3],
    radius: f64,
    half_extents: [f64; 3],
    /// Box axes in world axes, column by column.
    axes: [f64; 9],
}

impl SurfaceData {
    fn of(s: &Surface) -> Self {
        let mut d = SurfaceData {
            kind: "plane",
            point: [0.0; 3],
            direction: [0.0, 0.0, 1.0],
            radius: 0.0,
            half_extents: [0.0; 3],
            axes: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        };
        match s.shape() {
            Shape::Plane(p) => (d.point, d.direction) = (p.point(), p.unit_normal()),
            Shape::Sphere(p) => (d.kind, d.point, d.radius) = ("sphere", p.centre(), p.radius()),
            Shape::Cylinder(c) => {
                (d.kind, d.point, d.direction, d.radius) =
                    ("cylinder", c.point(), c.axis(), c.radius());
            }
            Shape::Box(b) => {
                (d.kind, d.point, d.half_extents) = ("box", b.centre(), b.half_extents());
                d.axes.copy_from_slice(b.axes().as_slice());
            }
        }
        d
    }
}

/// The 3-D animation: points per sample (index 0 the vehicle's centre of mass), the links
/// as pairs of point indices, and the vehicle's attitude.
#[derive(Serialize)]
struct Animation {
    t: Vec<f64>,
    n_points: usize,
    /// World positions, `3 × n_points` per sample.
    points: Vec<f32>,
    /// The vehicle's attitude as a quaternion (x, y, z, w) per sample.
    base_quat: Vec<f32>,
    segments: Vec<[usize; 2]>,
    joint_points: Vec<usize>,
    tip_point: usize,
    rotors: Vec<[f64; 3]>,
    rotor_radius: f64,
    body_radius: f64,
    wall: Option<WallData>,
    /// The surfaces besides the wall.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    surfaces: Vec<SurfaceData>,
    /// With surfaces: the direction of the contact force per sample (the normal at the tip
    /// of the surface nearest it), 3 per sample.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    force_directions: Vec<f32>,
    /// Contact force magnitude per sample (N).
    force: Vec<f32>,
    /// Direction of the wall's force on the tip (the wall normal towards the vehicle).
    force_direction: [f64; 3],
    /// Largest contact force of the run (N), drawn at half the vehicle's size.
    force_scale: f64,
}

/// A row of the summary table.
#[derive(Serialize)]
struct SummaryRow {
    quantity: &'static str,
    measured: f64,
    predicted: Option<f64>,
    unit: &'static str,
}

#[derive(Serialize)]
struct SimulateData {
    t: Vec<Option<f32>>,
    columns: BTreeMap<String, Vec<Option<f32>>>,
    plots: Vec<PlotData>,
    animation: Animation,
    summary: Vec<SummaryRow>,
}

/// Which points the page draws and how they are linked, from the model's tree: the
/// vehicle (0), each body's joint (1…n), each frame, and the centre of mass of every last
/// link without a frame.
struct Skeleton {
    /// Per extra point: the body and the position in it.
    fixed: Vec<(usize, Vec3<f64>)>,
    segments: Vec<[usize; 2]>,
    tip_point: usize,
}

fn skeleton(sc: &Scenario) -> Skeleton {
    let model = &sc.system.model;
    let nb = model.n_bodies();
    let mut fixed = Vec::new();
    let mut segments: Vec<[usize; 2]> = (1..nb).map(|i| [model.parent(i), i]).collect();
    let mut tip_point = 0;
    for (k, f) in model.frames.iter().enumerate() {
        let index = nb + fixed.len();
        fixed.push((f.body, f.position));
        segments.push([f.body, index]);
        if k == 0 {
            tip_point = index;
        }
    }
    for i in 1..nb {
        let has_child = (1..nb).any(|c| model.parent(c) == i);
        let has_frame = model.frames.iter().any(|f| f.body == i);
        if !has_child && !has_frame {
            let index = nb + fixed.len();
            fixed.push((i, model.links[i - 1].body.com));
            segments.push([i, index]);
            if tip_point == 0 {
                tip_point = index;
            }
        }
    }
    Skeleton {
        fixed,
        segments,
        tip_point,
    }
}

/// The quaternion (x, y, z, w) of the rotation matrix `r` (Shepperd's method).
fn quaternion(r: &Mat3<f64>) -> [f64; 4] {
    let q = nalgebra::UnitQuaternion::from_matrix(r);
    [q.i, q.j, q.k, q.w]
}

/// The animation's points and attitudes at the samples `idx` of `ts`.
fn animation(sc: &Scenario, ts: &TimeSeries, idx: &[usize]) -> Result<Animation> {
    let model = &sc.system.model;
    let sk = skeleton(sc);
    let nb = model.n_bodies();
    let n_points = nb + sk.fixed.len();
    let q_names: Vec<String> = model.state_names()[..6 + model.n_joints()].to_vec();
    let q_cols = q_names
        .iter()
        .map(|c| ts.column(c))
        .collect::<Result<Vec<_>>>()?;
    let force_col = ts.column("contact_force")?;
    let mut ws = Workspace::<f64>::new(model);
    let mut points = Vec::with_capacity(3 * n_points * idx.len());
    let mut base_quat = Vec::with_capacity(4 * idx.len());
    let mut force = Vec::with_capacity(idx.len());
    let mut q = vec![0.0; q_names.len()];
    for &k in idx {
        for (qi, col) in q.iter_mut().zip(&q_cols) {
            *qi = col.get(k).copied().filter(|v| v.is_finite()).unwrap_or(0.0);
        }
        joint_transforms(model, &mut ws, &q);
        let rot = vehicle_rotation(&ws);
        let p = Vec3::new(q[3], q[4], q[5]);
        let world = |b: Vec3<f64>| p + rot * b;
        let mut push = |v: Vec3<f64>| points.extend([v.x as f32, v.y as f32, v.z as f32]);
        for i in 0..nb {
            push(world(body_origin_in_base(&ws, i)));
        }
        for &(body, at) in &sk.fixed {
            let in_base = if body == 0 {
                at
            } else {
                body_origin_in_base(&ws, body) + body_rotation_to_base(&ws, body) * at
            };
            push(world(in_base));
        }
        base_quat.extend(quaternion(&rot).map(|v| v as f32));
        force.push(force_col.get(k).copied().unwrap_or(0.0) as f32);
    }
    let hubs: Vec<[f64; 3]> = sc
        .system
        .rotors
        .rotors()
        .iter()
        .map(|r| r.position)
        .collect();
    let arm = hubs
        .iter()
        .map(|h| (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt())
        .fold(0.0, f64::max);
    let body_radius = if arm > 0.0 { arm } else { 0.25 };
    let wall = sc.system.wall.as_ref().map(|w| WallData {
        point: w.point(),
        normal: w.normal(),
    });
    let force_direction = sc.system.wall.as_ref().map_or([1.0, 0.0, 0.0], |w| {
        let (n, c) = (w.normal(), w.point());
        let p0 = sc.initial.position;
        let side: f64 = (0..3).map(|i| n[i] * (p0[i] - c[i])).sum();
        if side >= 0.0 { n } else { n.map(|v| -v) }
    });
    let t = ts.column("t")?;
    let surfaces = &sc.system.environment.surfaces;
    let mut force_directions = Vec::new();
    if !surfaces.is_empty() {
        for k in 0..idx.len() {
            let at = 3 * (k * n_points + sk.tip_point);
            let tip = Vec3::new(
                points[at] as f64,
                points[at + 1] as f64,
                points[at + 2] as f64,
            );
            let nearest = surfaces
                .iter()
                .min_by(|a, b| a.distance(&tip).total_cmp(&b.distance(&tip)));
            let n = nearest.map_or(Vec3::zeros(), |s| s.normal(&tip));
            force_directions.extend(n.iter().map(|v| *v as f32));
        }
    }
    Ok(Animation {
        t: idx.iter().map(|&k| t[k]).collect(),
        n_points,
        points,
        base_quat,
        segments: sk.segments,
        joint_points: (1..nb).collect(),
        tip_point: sk.tip_point,
        rotors: hubs,
        rotor_radius: 0.35 * body_radius,
        body_radius,
        wall,
        surfaces: surfaces.iter().map(SurfaceData::of).collect(),
        force_directions,
        force_scale: force_col
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(1e-9, f64::max),
        force,
        force_direction,
    })
}

/// The summary table: what the run measured beside what the equations predict.
fn summary_rows(s: &Summary) -> Vec<SummaryRow> {
    let row = |quantity, measured, predicted, unit| SummaryRow {
        quantity,
        measured,
        predicted,
        unit,
    };
    let mut rows = Vec::new();
    if let Some(t) = s.contact_onset_s {
        rows.push(row("contact onset", t, None, "s"));
    }
    rows.push(row(
        "final contact force (impedance law at steady state)",
        s.contact_force_final,
        s.contact_force_expected,
        "N",
    ));
    rows.push(row(
        "final pitch (atan(f / m g))",
        s.pitch_final,
        s.pitch_expected,
        "rad",
    ));
    rows.push(row(
        "final distance from the position reference",
        s.position_error_final,
        None,
        "m",
    ));
    rows.push(row(
        "largest distance from the position reference",
        s.max_position_error,
        None,
        "m",
    ));
    rows.push(row("largest |joint angle|", s.max_joint_angle, None, "rad"));
    rows.push(row("pitch RMS", s.pitch_rms, None, "rad"));
    if let Some(u) = s.pitch_rms_uncompensated {
        rows.push(row("pitch RMS without compensation", u, None, "rad"));
    }
    rows.push(row(
        "integrator steps (accepted)",
        s.steps_accepted as f64,
        None,
        "",
    ));
    rows
}

/// Writes the report of a run of `sc` (summary `s`, samples `ts`, figures `specs`) to `path`.
pub fn write_simulate_report(
    path: &Path,
    sc: &Scenario,
    s: &Summary,
    ts: &TimeSeries,
    specs: &[FigureSpec],
) -> Result<()> {
    let idx = decimation(ts.len(), REPORT_SAMPLES);
    let pick = |v: &[f64]| -> Vec<f64> {
        idx.iter()
            .map(|&k| v.get(k).copied().unwrap_or(f64::NAN))
            .collect()
    };
    let mut columns = BTreeMap::new();
    let mut plots = Vec::new();
    for f in specs {
        for p in &f.panels {
            for c in &p.curves {
                columns
                    .entry(c.column.clone())
                    .or_insert_with(|| display_values(&pick(&c.values)));
            }
            plots.push(PlotData {
                title: p.caption.clone(),
                y_label: p.y_label.clone(),
                series: p
                    .curves
                    .iter()
                    .map(|c| SeriesData {
                        label: c.label.clone(),
                        column: c.column.clone(),
                        dashed: c.dashed,
                    })
                    .collect(),
            });
        }
    }
    let mut notes = vec![format!(
        "{}: {} s simulated ({} accepted steps).",
        sc.description, s.t_end, s.steps_accepted
    )];
    if idx.len() < ts.len() {
        notes.push(format!(
            "For display the {} samples of timeseries.csv are thinned to every {}th ({} samples); the CSV holds them all.",
            ts.len(),
            idx.get(1).copied().unwrap_or(1),
            idx.len()
        ));
    }
    let page = Page {
        title: format!("muav simulate: {}", sc.name),
        kind: PageKind::Simulate,
        notes,
        data: SimulateData {
            t: display_values(&pick(&ts.column("t")?)),
            columns,
            plots,
            animation: animation(sc, ts, &idx)?,
            summary: summary_rows(s),
        },
    };
    write_report(path, &page)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{builtin, figure_specs, simulate, timeseries_columns};

    /// A run of `name` over `t_end` seconds, sampled in memory.
    fn run(name: &str, t_end: f64) -> (Scenario, Summary, TimeSeries) {
        let mut sc = builtin(name).unwrap();
        sc.t_end = t_end;
        let mut ts = TimeSeries::new(timeseries_columns(&sc.closed_loop(None).unwrap()));
        let s = simulate(&sc, None, Some(&mut ts)).unwrap().summary;
        (sc, s, ts)
    }

    #[test]
    fn animated_tip_is_the_simulated_tip() {
        // The page's tip comes from the model's kinematics of the sampled state; the
        // simulator's tip_x column from its own frame kinematics. They must agree.
        let (sc, _, ts) = run("trajectory-tracking", 2.0);
        let idx = decimation(ts.len(), 200);
        let a = animation(&sc, &ts, &idx).unwrap();
        let (tip_x, x_ref) = (ts.column("tip_x").unwrap(), ts.column("x_ref").unwrap());
        for (f, &k) in idx.iter().enumerate() {
            let world_x = f64::from(a.points[3 * (f * a.n_points + a.tip_point)]);
            let expected = tip_x[k] + x_ref[k];
            assert!(
                (world_x - expected).abs() < 1e-5,
                "sample {k}: {world_x} vs {expected}"
            );
        }
        // One link from the vehicle to the joint, one from the joint to the tip.
        assert_eq!(a.segments, vec![[0, 1], [1, 2]]);
        assert!(a.wall.is_some());
        // The wall's normal points at the vehicle, and so does the force on the tip.
        assert_eq!(a.force_direction, [-1.0, 0.0, 0.0]);
    }

    #[test]
    fn base_quaternion_turns_body_axes_like_the_euler_angles() {
        let (sc, _, ts) = run("coupling", 1.0);
        let idx = decimation(ts.len(), 50);
        let a = animation(&sc, &ts, &idx).unwrap();
        let theta = ts.column("theta").unwrap();
        for (f, &k) in idx.iter().enumerate() {
            let q = &a.base_quat[4 * f..4 * f + 4];
            // Pure pitch about y (roll and yaw stay at zero in this run): q = (0, sin θ/2, 0, cos θ/2).
            let half = 0.5 * theta[k];
            assert!((f64::from(q[1]) - half.sin()).abs() < 1e-4, "sample {k}");
            assert!((f64::from(q[3]) - half.cos()).abs() < 1e-4, "sample {k}");
        }
    }

    #[test]
    fn a_twenty_second_report_stays_under_five_megabytes() {
        let (sc, s, ts) = run("trajectory-tracking", 20.0);
        let specs = figure_specs(&sc, &ts, None).unwrap();
        let dir = std::env::temp_dir().join(format!("muav-report-size-{}", std::process::id()));
        let path = dir.join("report.html");
        write_simulate_report(&path, &sc, &s, &ts, &specs).unwrap();
        let size = std::fs::metadata(&path).unwrap().len();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(size < 5_000_000, "{size} bytes");
    }
}
