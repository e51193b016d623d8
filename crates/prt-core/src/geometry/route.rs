//! A route as given (its geometry, top speed and links) and as prepared for
//! sampling, with the check that a chain's links meet.

use std::sync::Arc;

use super::element::Element;
use super::sampler::{Prepared, Sampled, sample_parts};
use super::track::{Spacing, Track, segment_count};
use crate::driving::RouteDriving;
use crate::error::{ErrorKind, Result, RouteId};
use crate::numeric::unwrap_angle;

/// Where and how a route given by elements begins.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub heading_rad: f64,
}

/// A route's centerline before sampling.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Points `[x, y, z]` in m, interpolated by a C2 cubic spline.
    Waypoints(Vec<[f64; 3]>),
    /// Alignment elements in order, from a starting pose.
    Elements { start: Pose, elements: Vec<Element> },
    /// Network links driven one after the other (their geometry is waypoints
    /// or elements). Shared, since every route over a link holds it: the
    /// station pairs of a network are many routes over few links.
    Chain(Vec<Arc<Link>>),
}

/// One network link of a route that follows links.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub id: String,
    pub geometry: Geometry,
    /// The link's own top speed, if lower than the limits'.
    pub max_speed_mps: Option<f64>,
    /// The substation section that feeds it, if the network names one.
    pub section: Option<String>,
}

/// Where along a route that follows links each of its links lies.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkStretch {
    pub link_id: String,
    pub section: Option<String>,
    /// From the route's start, m, as its samples' `s_m` have it.
    pub start_m: f64,
    pub end_m: f64,
}

/// A stretch of the route with its own top speed (e.g. a network link's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedZone {
    pub start_m: f64,
    pub end_m: f64,
    pub max_speed_mps: f64,
}

/// A route between two stops.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pub id: String,
    pub geometry: Geometry,
    /// Overrides the limits' top speed along the whole route when lower.
    pub max_speed_mps: Option<f64>,
    /// The route's own driving mode and speed trace, if it has them.
    pub driving: RouteDriving,
}

impl Route {
    /// A route through plan waypoints `[x, y]` (elevation 0).
    pub fn from_waypoints_2d(id: impl Into<String>, points: &[[f64; 2]]) -> Route {
        let points = points.iter().map(|&[x, y]| [x, y, 0.0]).collect();
        Route {
            id: id.into(),
            geometry: Geometry::Waypoints(points),
            max_speed_mps: None,
            driving: Default::default(),
        }
    }

    /// A route through waypoints `[x, y, z]`.
    pub fn from_waypoints(id: impl Into<String>, points: Vec<[f64; 3]>) -> Route {
        Route {
            id: id.into(),
            geometry: Geometry::Waypoints(points),
            max_speed_mps: None,
            driving: Default::default(),
        }
    }

    /// A route of alignment elements starting at the origin heading along +x.
    pub fn from_elements(id: impl Into<String>, elements: Vec<Element>) -> Route {
        Route {
            id: id.into(),
            geometry: Geometry::Elements {
                start: Pose::default(),
                elements,
            },
            max_speed_mps: None,
            driving: Default::default(),
        }
    }

    pub fn with_max_speed_mps(mut self, max_speed_mps: f64) -> Route {
        self.max_speed_mps = Some(max_speed_mps);
        self
    }

    /// Samples the centerline every `step_m` (rounded so the end is a sample).
    pub fn sample(&self, step_m: f64) -> Result<Track> {
        self.sample_with(step_m, Spacing::Even, true)
    }

    /// Samples the centerline at `step_m`, spaced as `spacing` says
    /// (the minimum-time evaluation's spacing is [`Route::minimum_time_spacing`]).
    pub fn sample_spaced(&self, step_m: f64, spacing: Spacing) -> Result<Track> {
        self.sample_with(step_m, spacing, true)
    }

    /// How the minimum-time evaluation spaces this route's samples: from
    /// the start for a route along links (a station pair's, or one that
    /// names its links), so that routes from one station share them;
    /// evenly otherwise.
    pub fn minimum_time_spacing(&self) -> Spacing {
        match self.geometry {
            Geometry::Chain(_) => Spacing::FromStart,
            _ => Spacing::Even,
        }
    }

    /// The same without plan positions: `x_m` and `y_m` stay empty. The
    /// evaluation needs only heading, curvature and elevation, and skipping
    /// the position integral saves most of the sampling time.
    pub fn sample_without_positions(&self, step_m: f64) -> Result<Track> {
        self.sample_with(step_m, Spacing::Even, false)
    }

    /// The centerline's length, m (for a spline, its arc length), which
    /// needs the geometry prepared but not sampled.
    pub fn length_m(&self) -> Result<f64> {
        Ok(self.prepare()?.length_m)
    }

    /// The length without preparing anything, m: exact for elements, the
    /// plan polyline through the waypoints for a spline (which is a little
    /// longer). Not checked: bad geometry gives what its numbers give.
    pub fn approximate_length_m(&self) -> f64 {
        fn of(geometry: &Geometry) -> f64 {
            match geometry {
                Geometry::Elements { elements, .. } => elements.iter().map(|e| e.length_m).sum(),
                Geometry::Waypoints(points) => points
                    .windows(2)
                    .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                    .sum(),
                Geometry::Chain(links) => links.iter().map(|l| of(&l.geometry)).sum(),
            }
        }
        of(&self.geometry)
    }

    /// For a route that follows links, each link's stretch of s in order
    /// (the last one ends at the route's length); `None` for other geometry.
    /// A spline link's length is its arc length, so this prepares the geometry.
    pub fn link_stretches(&self) -> Result<Option<Vec<LinkStretch>>> {
        let Geometry::Chain(links) = &self.geometry else {
            return Ok(None);
        };
        let prepared = self.prepare()?;
        let mut start_m = 0.0;
        let stretches = links
            .iter()
            .zip(&prepared.parts)
            .map(|(link, (part, _))| {
                let end_m = start_m + part.length_m();
                let stretch = LinkStretch {
                    link_id: link.id.clone(),
                    section: link.section.clone(),
                    start_m,
                    end_m,
                };
                start_m = end_m;
                stretch
            })
            .collect();
        Ok(Some(stretches))
    }

    fn sample_with(&self, step_m: f64, spacing: Spacing, positions: bool) -> Result<Track> {
        self.prepare()?
            .sample_columns(step_m, spacing, positions, true, Track::default(), None)
    }

    /// The geometry checked and ready to sample: every part prepared (a
    /// spline's arc length integrated), the joints between links checked.
    pub(crate) fn prepare(&self) -> Result<PreparedRoute<'_>> {
        self.prepare_after(Vec::new())
    }

    /// [`Route::prepare`], with `parts` the prepared first links of this
    /// route (those of a route before it that began with the same links):
    /// only the rest are prepared, and the joints from the last of them on
    /// checked.
    pub(super) fn prepare_after(
        &self,
        mut parts: Vec<(Prepared, Option<f64>)>,
    ) -> Result<PreparedRoute<'_>> {
        let route = RouteId::from(self.id.as_str());
        if let Some(v) = self.max_speed_mps
            && !(v.is_finite() && v > 0.0)
        {
            return Err(ErrorKind::InvalidRouteSpeed { route, value: v }.into());
        }
        let parts: Vec<(Prepared, Option<f64>)> = match &self.geometry {
            Geometry::Chain(links) => {
                let kept = parts.len().min(links.len());
                parts.truncate(kept);
                parts.reserve(links.len() - kept);
                for link in &links[kept..] {
                    if let Some(v) = link.max_speed_mps
                        && !(v.is_finite() && v > 0.0)
                    {
                        return Err(ErrorKind::InvalidRouteSpeed {
                            route: RouteId::link(&link.id),
                            value: v,
                        }
                        .into());
                    }
                    parts.push((
                        Prepared::new(&RouteId::link(&link.id), &link.geometry)?,
                        link.max_speed_mps,
                    ));
                }
                check_joints(&route, links, &parts, kept.max(1))?;
                parts
            }
            geometry => vec![(Prepared::new(&route, geometry)?, None)],
        };
        let length_m = parts.iter().map(|(p, _)| p.length_m()).sum();
        Ok(PreparedRoute {
            route: self,
            parts,
            length_m,
        })
    }
}

/// A route whose geometry is prepared ([`Route::prepare`]).
pub(crate) struct PreparedRoute<'a> {
    route: &'a Route,
    parts: Vec<(Prepared, Option<f64>)>,
    pub length_m: f64,
}

impl PreparedRoute<'_> {
    /// The prepared parts, for [`Route::prepare_after`] of a route that
    /// begins with the same links.
    pub(super) fn into_parts(self) -> Vec<(Prepared, Option<f64>)> {
        self.parts
    }

    /// The number of samples at `step_m`, or the step's error.
    pub fn sample_count(&self, step_m: f64) -> Result<usize> {
        Ok(segment_count(&self.route.id, self.length_m, step_m)? + 1)
    }

    /// For a summary only: without positions, and without the per-sample
    /// curvature and grade columns, which only a trace shows.
    /// Also without `s_m` ([`Track::s_at`] gives it), and into the buffers
    /// of `track`, which a batch reuses from route to route: a long route's
    /// columns are megabytes, and fresh ones would page-fault on every route.
    pub fn sample_for_summary_into(
        &self,
        step_m: f64,
        spacing: Spacing,
        track: &mut Track,
    ) -> Result<()> {
        *track = self.sample_columns(step_m, spacing, false, false, std::mem::take(track), None)?;
        Ok(())
    }

    /// Samples without positions, with every trace column.
    pub fn sample_without_positions(&self, step_m: f64, spacing: Spacing) -> Result<Track> {
        self.sample_columns(step_m, spacing, false, true, Track::default(), None)
    }

    /// [`PreparedRoute::sample_for_summary_into`] for a route whose first
    /// `from_part` parts are those of the route `track` and `kept` were
    /// last sampled for: their samples are kept where they can be, and what
    /// this route leaves goes into `kept` for the next. Spaced from the
    /// start, the columns are the same bit for bit as sampled afresh.
    pub(crate) fn sample_for_summary_keeping(
        &self,
        step_m: f64,
        spacing: Spacing,
        track: &mut Track,
        kept: &mut Sampled,
        from_part: usize,
    ) -> Result<()> {
        let buffers = std::mem::take(track);
        *track = self.sample_columns(
            step_m,
            spacing,
            false,
            false,
            buffers,
            Some((kept, from_part)),
        )?;
        Ok(())
    }

    /// [`Route::minimum_time_spacing`].
    pub fn minimum_time_spacing(&self) -> Spacing {
        self.route.minimum_time_spacing()
    }

    fn sample_columns(
        &self,
        step_m: f64,
        spacing: Spacing,
        positions: bool,
        trace_columns: bool,
        buffers: Track,
        keep: Option<(&mut Sampled, usize)>,
    ) -> Result<Track> {
        let route = self.route;
        let mut track = sample_parts(
            &route.id,
            &self.parts,
            (step_m, spacing),
            positions,
            trace_columns,
            buffers,
            keep,
        )?;
        if let Some(v) = route.max_speed_mps {
            track.speed_zones.push(SpeedZone {
                start_m: 0.0,
                end_m: track.length_m,
                max_speed_mps: v,
            });
        }
        Ok(track)
    }
}

/// Where a link begins and ends, and its length.
pub fn link_ends(link: &Link) -> Result<([f64; 3], [f64; 3], f64)> {
    let p = Prepared::new(&RouteId::link(&link.id), &link.geometry)?;
    let (a, b) = (p.point_at(0.0), p.point_at(p.length_m()));
    Ok(([a.x, a.y, a.z], [b.x, b.y, b.z], p.length_m()))
}

/// Largest gap between consecutive links of a chain, m.
pub const JOINT_GAP_TOLERANCE_M: f64 = 0.05;
/// Largest kink between consecutive links of a chain, degrees.
pub const JOINT_KINK_TOLERANCE_DEG: f64 = 3.0;

/// Checks the joints between parts, from the one before part `from` on.
fn check_joints(
    route: &RouteId,
    links: &[Arc<Link>],
    parts: &[(Prepared, Option<f64>)],
    from: usize,
) -> Result<()> {
    for k in from..parts.len() {
        let end = parts[k - 1].0.point_at(parts[k - 1].0.length_m());
        let start = parts[k].0.point_at(0.0);
        let gap_m = (end.x - start.x)
            .hypot(end.y - start.y)
            .hypot(end.z - start.z);
        let kink_deg = (unwrap_angle(end.heading, start.heading) - end.heading)
            .abs()
            .to_degrees();
        if gap_m > JOINT_GAP_TOLERANCE_M || kink_deg > JOINT_KINK_TOLERANCE_DEG {
            return Err(ErrorKind::LinkJoint {
                route: route.clone(),
                from_link: links[k - 1].id.clone(),
                to_link: links[k].id.clone(),
                gap_m,
                kink_deg,
            }
            .into());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Direction;

    #[test]
    fn bad_geometry_is_named() {
        let msg = |r: Route| r.sample(0.1).unwrap_err().to_string();
        assert_eq!(
            msg(Route::from_waypoints_2d("a", &[[0.0, 0.0]])),
            "route \"a\": 1 waypoint(s) given, at least 2 are needed"
        );
        assert_eq!(
            msg(Route::from_waypoints_2d(
                "b",
                &[[0.0, 0.0], [1.0, f64::NAN]]
            )),
            "route \"b\": waypoint 1 has a non-finite coordinate y = NaN"
        );
        assert!(
            msg(Route::from_waypoints_2d(
                "c",
                &[[0.0, 0.0], [5.0, 0.0], [5.0, 0.0]]
            ))
            .starts_with("route \"c\": waypoint 2 (5, 0) is 0e0 m from waypoint 1")
        );
        assert_eq!(
            msg(Route::from_elements(
                "d",
                vec![
                    Element::line(10.0),
                    Element::arc(5.0, -3.0, Direction::Left)
                ]
            )),
            "route \"d\": element 1 (arc): radius_m = -3 must be finite and positive"
        );
        assert_eq!(
            msg(Route::from_elements("e", vec![Element::line(0.0)])),
            "route \"e\": element 0 (line): length_m = 0 must be finite and positive"
        );
        assert!(
            msg(Route::from_elements(
                "f",
                vec![Element::clothoid(5.0, None, Some(0.0), Direction::Left)]
            ))
            .starts_with(
                "route \"f\": element 0 (clothoid): end_radius_m = 0 must be finite and positive"
            )
        );
        assert_eq!(
            msg(Route::from_elements("g", vec![])),
            "route \"g\": no elements given"
        );
        let err = Route::from_elements("h", vec![Element::line(1.0)])
            .sample(0.8)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("route \"h\": step_m = 0.8 must be at most half the route length"),
            "{err}"
        );
        let err = Route::from_elements("i", vec![Element::line(1.0)])
            .sample(-0.1)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("route \"i\": step_m = -0.1 must be finite and positive"),
            "{err}"
        );
    }
}
