//! # prt-core
//!
//! Traction power and energy of Personal Rapid Transit vehicles, after the
//! method of "Simulation method for determining traction power of ATN–PRT
//! vehicle" (Eco-Mobility project, Warsaw University of Technology).
//!
//! A route between two stops is a centerline ([`geometry::Route`]: waypoints
//! through a C2 spline, or line / arc / clothoid elements with grades),
//! sampled along arc length into a [`geometry::Track`]. It is driven
//! ([`driving`]) by the minimum-time profile under [`profile::Limits`], by a
//! given [`SpeedTrace`], through the paper's Fig. 6b drive loop
//! ([`drive_loop`]), or by a jerk-limited [`comfort`] profile;
//! [`power::evaluate`] splits the traction power
//! into kinetic, aerodynamic, loss-map and grade parts (eq. 5–8) with the
//! [`loss_map::LossMap`] of Table 1 and 2 and a [`vehicle::Vehicle`], and
//! sums them into a [`power::Summary`]. [`power::power_breakdown`] gives the
//! same split for one vehicle state, for simulators that step vehicles
//! themselves.
//!
//! ```
//! use prt_core::{Direction, Driving, Element, Route, Settings, evaluate_route};
//!
//! // 20 m straight, a 90° left curve of R = 15 m, 20 m straight
//! let route = Route::from_elements("r1", vec![
//!     Element::line(20.0),
//!     Element::arc(15.0 * std::f64::consts::FRAC_PI_2, 15.0, Direction::Left),
//!     Element::line(20.0),
//! ]);
//! let result = evaluate_route(&route, &Settings::default(), &Driving::MinimumTime, false)?;
//! let s = &result.summary;
//! assert!(s.max_lateral_accel_mps2 <= 1.5 + 1e-12);
//! assert!(s.energy_kinetic_j.abs() < 1e-6); // standstill to standstill
//! println!("{:.1} s, {:.1} kJ, peak {:.1} kW", s.time_s, s.energy_net_j / 1e3, s.peak_power_w / 1e3);
//! # Ok::<(), prt_core::Error>(())
//! ```
//!
//! All quantities are SI and carry their unit in their name (`speed_mps`,
//! `curvature_per_m`, `energy_net_j`).
//!
//! # Map of the modules
//!
//! | module | what it holds |
//! | --- | --- |
//! | [`geometry`] | the centerline: [`Route`], [`Element`], the sampled [`Track`]; `element`, `route`, `track`, `sampler` (the grid and its joints), `alignment` (elements), `spline` (waypoints: the tridiagonal solve and the arc-length walk, whose file opens with its mathematics) |
//! | `numeric`, `arith` | quadrature, angle unwrapping and binary search; plain and fused multiply-add builds of the hot loops |
//! | [`profile`] | [`Limits`], the [`Profile`] on a track's samples, the minimum-time passes |
//! | [`speed_trace`] | a [`SpeedTrace`] given from outside: its checks, and its mapping onto a track |
//! | [`comfort`] | the jerk-limited comfort profile ([`comfort::Comfort`]) and the jerks a profile reaches ([`comfort::jerks`]) |
//! | [`loss_map`] | [`LossMap`], Tables 1–2, the bilinear lookup and its one checked form |
//! | [`vehicle`] | [`Vehicle`] and its presets |
//! | [`drive_loop`] | the paper's Fig. 6b loop (speed controller, force controller, linear motor) driving a pod along a reference: [`drive_loop::DriveLoop`], [`drive_loop::drive`], the [`drive_loop::LoopRun`] and its profile for [`power::evaluate`] |
//! | [`power`] | the breakdown P_T = P_K + P_V + P_D along a track, the [`Summary`], one state's [`power_breakdown`] |
//! | [`driving`] | how a route is driven: the modes, a route's own mode and trace, the rules between them, each mode's report |
//! | [`mod@evaluate`] | [`Settings`] (and their overrides), [`Driving`], [`evaluate_route`] |
//! | [`fleet`] | pods a traffic simulator steps ([`fleet::Fleet`]): `advance` (the simulator moved them) and `step` (an acceleration), each step's power as the evaluation's for one segment, energies per pod; `track` (a route's columns for stepping), `step` (one pod's step), `problem` ([`fleet::PodProblem`]) |
//! | [`batch`] | the worker pool and [`batch::evaluate_all`] |
//! | [`memory`] | the memory policies: the working-memory budget, reused buffers, traces held for writing |
//! | [`input`] | the JSON and JSON Lines input: serde types, settings resolution, reading files |
//! | [`read`] | every file read bounded by bytes actually read (or mapped), and interruptible ([`Cancel`]) when it blocks |
//! | [`network`] | nodes, links, stations, shortest paths, station-pair routes |
//! | [`synth`] | deterministic synthetic candidate routes, and networks of stations ([`synth::network`]) |
//! | [`sizing`] | the paper's further work: the drive characteristic, the supercapacitor on a limited supply, the fleet's substation load ([`sizing::Sizer`]) |
//! | [`error`] | [`Error`] over [`ErrorKind`], with accessors for the route, field, value and position |

// `!(x > 0.0)` is how this crate says "not positive, or NaN": keep it
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// no input may panic the library: every fallible step is an error, and the
// few that cannot fail say why beside an `#[allow]`
#![deny(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

mod arith;
pub mod batch;
pub mod comfort;
pub mod drive_loop;
pub mod driving;
pub mod error;
pub mod evaluate;
pub mod fleet;
pub mod geometry;
pub mod input;
pub mod loss_map;
pub mod memory;
pub mod network;
mod numeric;
pub mod power;
pub mod profile;
pub mod read;
pub mod sizing;
pub mod speed_trace;
mod sweep;
pub mod synth;
pub mod vehicle;

pub use error::{Error, ErrorKind, Result};
pub use evaluate::{
    DEFAULT_STEP_M, Driving, Settings, SettingsOverrides, evaluate_as_given, evaluate_route,
};
pub use geometry::{
    Direction, Element, ElementKind, Geometry, Pose, Route, Spacing, SpeedZone, Track,
};
pub use loss_map::{LossMap, OutOfRange};
pub use power::{
    Evaluation, PowerBreakdown, Summary, Trace, VehicleState, evaluate, power_breakdown,
};
pub use profile::{Limits, Profile, SpeedTrace, minimum_time};
pub use read::Cancel;
pub use vehicle::{Vehicle, VehiclePatch};
