//! # prt-core
//!
//! Traction power and energy of Personal Rapid Transit vehicles, after the
//! method of "Simulation method for determining traction power of ATN–PRT
//! vehicle" (Eco-Mobility project, Warsaw University of Technology).
//!
//! A route between two stops is a centerline ([`geometry::Route`]: waypoints
//! through a C2 spline, or line / arc / clothoid elements with grades),
//! sampled along arc length into a [`geometry::Track`]. It is driven either
//! by the minimum-time profile under [`profile::Limits`] or by a given
//! [`profile::SpeedTrace`]; [`power::evaluate`] splits the traction power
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

// `!(x > 0.0)` is how this crate says "not positive, or NaN": keep it
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// a route that fails to parse travels through a batch as an (id, Error) value
// beside the parsed ones; errors carry their data, which makes the Err large

mod arith;
pub mod batch;
pub mod error;
pub mod geometry;
pub mod loss_map;
pub mod network;
pub mod power;
pub mod profile;
pub mod synth;
pub mod vehicle;

pub use batch::{DEFAULT_STEP_M, Driving, Settings, evaluate_route};
pub use error::{Error, ErrorKind, Result};
pub use geometry::{Direction, Element, ElementKind, Geometry, Pose, Route, SpeedZone, Track};
pub use loss_map::{LossMap, OutOfRange};
pub use power::{
    Evaluation, PowerBreakdown, Summary, Trace, VehicleState, evaluate, power_breakdown,
};
pub use profile::{Limits, Profile, SpeedTrace, minimum_time};
pub use vehicle::{Vehicle, VehiclePatch};
