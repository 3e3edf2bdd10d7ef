//! The side view (world x–z plane) of a closed loop at a state: the picture of the
//! environments' `render()` and the `side_view` figure of a run with surfaces.

use crate::closed_loop::ClosedLoop;
use crate::dynamics::{Workspace, frame_in_base, joint_transforms};
use crate::output::SideView;
use crate::spatial::Vec3;
use crate::spatial::products::mat_vec;

/// What a side view shows besides the vehicle and arm at the state.
#[derive(Clone, Debug, Default)]
pub struct SideViewExtras {
    /// Time (s).
    pub time: f64,
    /// The station (position reference, world).
    pub station: [f64; 3],
    /// Measured contact force (N).
    pub contact_force: f64,
    /// Desired contact force (N).
    pub force_desired: f64,
    /// The contact force on the tip (world, N).
    pub force: [f64; 3],
    /// The tip's path (world x, z).
    pub trail: Vec<[f64; 2]>,
}

/// The side view of `sys` at the model state `x` (its first `[q, ν]` entries): vehicle, rotor
/// hubs, arm links, tip, the wall and the surfaces seen as circles.
pub fn side_view(sys: &ClosedLoop, x: &[f64], extras: SideViewExtras) -> SideView {
    let m = sys.model();
    let mut d = Workspace::<f64>::new(m);
    joint_transforms(m, &mut d, &x[..m.nv()]);
    let pos = Vec3::new(x[3], x[4], x[5]);
    let rot = d.rotation();
    let world = |r: &Vec3<f64>| {
        let p = pos + mat_vec(&rot, r);
        [p[0], p[2]]
    };
    let origin = |b: usize| -> Vec3<f64> {
        if b == 0 {
            Vec3::zeros()
        } else {
            d.body_from_base(b).trans
        }
    };
    let mut links: Vec<[[f64; 2]; 2]> = (1..m.n_bodies())
        .map(|b| [world(&origin(m.parent(b))), world(&origin(b))])
        .collect();
    let tip_frame = sys.tip_frame();
    let tip = world(&frame_in_base(m, &d, tip_frame));
    links.push([world(&origin(m.frames[tip_frame].body)), tip]);
    let plant = sys.plant();
    let rotors = plant
        .rotors()
        .rotors()
        .iter()
        .map(|r| world(&Vec3::from(r.position)))
        .collect();
    let (wall_point, wall_normal) = plant
        .wall()
        .map(|w| {
            let (p, n) = (w.point(), w.normal());
            ([p[0], p[2]], [n[0], n[2]])
        })
        .unwrap_or(([f64::INFINITY, 0.0], [-1.0, 0.0]));
    let s = extras.station;
    SideView {
        centre: [s[0], s[2]],
        body: world(&Vec3::zeros()),
        rotors,
        links,
        tip,
        wall_point,
        wall_normal,
        circles: plant
            .surfaces()
            .iter()
            .filter_map(|s| s.side_section())
            .collect(),
        trail: extras.trail,
        force: [extras.force[0], extras.force[2]],
        contact_force: extras.contact_force,
        force_desired: extras.force_desired,
        time: extras.time,
    }
}
