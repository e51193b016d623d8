//! The accessors of [`Error`]: what an error names, read from one match
//! over every kind, so that adding a kind without saying what it names
//! does not compile.

use super::{Error, ErrorKind, GradeAt, RouteId};

impl Error {
    /// The kind's name: `"NoPath"`, `"CurvatureOutsideLossMap"`, ...
    pub fn kind_name(&self) -> &'static str {
        self.named().name
    }

    /// The id of the route the error is about, if it is about one.
    pub fn route_id(&self) -> Option<&str> {
        let named = self.named();
        named
            .route
            .filter(|r| r.kind == "route")
            .map(|r| r.id.as_str())
    }

    /// The id of the network link the error is about, if it is about one.
    pub fn link_id(&self) -> Option<&str> {
        let named = self.named();
        named.link.or_else(|| {
            named
                .route
                .filter(|r| r.kind == "link")
                .map(|r| r.id.as_str())
        })
    }

    /// The input key (`"radius_m"`, `"max_accel_mps2"`, `"waypoints"`,
    /// `"links"`) whose value is wrong, if the error names one.
    pub fn field(&self) -> Option<&str> {
        self.named().field
    }

    /// The number that is wrong (the field's value, the speed or radius
    /// outside the loss map), if the error names one.
    pub fn value(&self) -> Option<f64> {
        self.named().value
    }

    /// Where along the route it went wrong, m, if the error says.
    pub fn s_m(&self) -> Option<f64> {
        self.named().s_m
    }

    /// Whether the error is the network's: it cannot be built, a link of it
    /// cannot be driven, or it cannot give a route.
    pub fn is_network(&self) -> bool {
        let named = self.named();
        named.network || named.route.is_some_and(|r| r.kind == "link")
    }

    /// Whether a speed or a curvature left the loss map.
    pub fn is_outside_loss_map(&self) -> bool {
        self.named().outside_loss_map
    }

    /// What the error names, from one match over every kind, so that each
    /// kind says what its accessors give.
    fn named(&self) -> Named<'_> {
        use ErrorKind as K;
        let n = Named::of;
        match self.kind() {
            K::TooFewWaypoints { route, .. } => {
                n("TooFewWaypoints").route(route).field("waypoints")
            }
            K::NonFiniteWaypoint { route, value, .. } => n("NonFiniteWaypoint")
                .route(route)
                .field("waypoints")
                .value(*value),
            K::DuplicateWaypoint { route, .. } => {
                n("DuplicateWaypoint").route(route).field("waypoints")
            }
            K::WaypointDimension { route, .. } => {
                n("WaypointDimension").route(route).field("waypoints")
            }
            K::ChainInLink { route } => n("ChainInLink").route(route),
            K::EmptyInput { .. } => n("EmptyInput"),
            K::InputNotObject { .. } => n("InputNotObject"),
            K::GeoJsonNamedJson { .. } => n("GeoJsonNamedJson"),
            K::NotFeatureCollection { .. } => n("NotFeatureCollection"),
            K::GeoJsonFeature { route, fault, .. } => {
                let named = n("GeoJsonFeature").route(route);
                let named = match fault.field() {
                    Some(field) => named.field(field),
                    None => named,
                };
                match fault.value() {
                    Some(value) => named.value(value),
                    None => named,
                }
            }
            K::InvalidJson { .. } => n("InvalidJson"),
            K::InvalidRouteText { route, .. } => n("InvalidRouteText").route(route),
            K::DuplicateKey { route, key, .. } => n("DuplicateKey").route(route).field(key),
            K::NoRoutes { .. } => n("NoRoutes"),
            K::RoutesInConfig { .. } => n("RoutesInConfig"),
            K::InvalidRouteJson { route, .. } => n("InvalidRouteJson").route(route),
            K::InvalidElementJson { route, .. } => n("InvalidElementJson").route(route),
            K::UnknownElementType { route, .. } => {
                n("UnknownElementType").route(route).field("type")
            }
            K::ForeignElementField { route, field, .. } => {
                n("ForeignElementField").route(route).field(field)
            }
            K::MissingElementField { route, field, .. } => {
                n("MissingElementField").route(route).field(field)
            }
            K::ClothoidWithoutRadius { route, .. } => n("ClothoidWithoutRadius").route(route),
            K::WaypointsAndElements { route, .. } => n("WaypointsAndElements").route(route),
            K::NoGeometry { route, .. } => n("NoGeometry").route(route),
            K::StartWithWaypoints { route, .. } => {
                n("StartWithWaypoints").route(route).field("start")
            }
            K::StartOnLink { link } => n("StartOnLink").link(link).field("start").network(),
            K::LineTooLong { route, .. } => n("LineTooLong").route(route),
            K::LineNotUtf8 { route, .. } => n("LineNotUtf8").route(route),
            K::LineNotObject { route, .. } => n("LineNotObject").route(route),
            K::InvalidLineJson { route, .. } => n("InvalidLineJson").route(route),
            K::ReadLine { .. } => n("ReadLine"),
            K::NonFiniteNode { field, value, .. } => {
                n("NonFiniteNode").field(field).value(*value).network()
            }
            K::DuplicateId { .. } => n("DuplicateId").field("id").network(),
            K::UnknownStationPairs { .. } => {
                n("UnknownStationPairs").field("station_pairs").network()
            }
            K::UnknownNode { link, end, .. } => {
                n("UnknownNode").link(link).field(end.key()).network()
            }
            K::LinkOffNode { link, gap_m, .. } => {
                n("LinkOffNode").link(link).value(*gap_m).network()
            }
            K::LinksAndGeometry { route, .. } => n("LinksAndGeometry").route(route),
            K::NoNetwork { route, .. } => n("NoNetwork").route(route).field("links").network(),
            K::NoLinks { route, .. } => n("NoLinks").route(route).field("links").network(),
            K::UnknownLink { route, link, .. } => n("UnknownLink")
                .route(route)
                .link(link)
                .field("links")
                .network(),
            K::BrokenLink {
                route,
                link,
                link_error,
                ..
            } => {
                let cause = link_error.named();
                Named {
                    field: cause.field,
                    value: cause.value,
                    s_m: cause.s_m,
                    ..n("BrokenLink").route(route).link(link).network()
                }
            }
            K::LinksNotJoined { route, .. } => {
                n("LinksNotJoined").route(route).field("links").network()
            }
            K::UnknownStation { route, .. } => n("UnknownStation")
                .route(route)
                .field("station_pairs")
                .network(),
            K::StationAtUnknownNode { route, .. } => n("StationAtUnknownNode")
                .route(route)
                .field("node")
                .network(),
            K::SameNode { route, .. } => n("SameNode").route(route).network(),
            K::NoPath { route, .. } => n("NoPath").route(route).network(),
            K::LinkJoint { route, .. } => n("LinkJoint").route(route).network(),
            K::TooManyWaypoints { route, .. } => {
                n("TooManyWaypoints").route(route).field("waypoints")
            }
            K::WaypointTooFar { route, value, .. } => n("WaypointTooFar")
                .route(route)
                .field("waypoints")
                .value(*value),
            K::NonFiniteCurvature { route, s_m } => n("NonFiniteCurvature").route(route).s_m(*s_m),
            K::WaypointCusp { route, .. } => n("WaypointCusp").route(route).field("waypoints"),
            K::RouteTooLong {
                route, length_m, ..
            } => n("RouteTooLong")
                .route(route)
                .field("length_m")
                .value(*length_m),
            K::NonFiniteResult {
                route,
                field,
                value,
            } => n("NonFiniteResult").route(route).field(field).value(*value),
            K::InvalidSettingsStep { value } => {
                n("InvalidSettingsStep").field("step_m").value(*value)
            }
            K::Panicked { .. } => n("Panicked"),
            K::Cancelled => n("Cancelled"),
            K::ReadCancelled { .. } => n("ReadCancelled"),
            K::NoElements { route } => n("NoElements").route(route).field("elements"),
            K::InvalidElement {
                route,
                field,
                value,
                ..
            } => n("InvalidElement").route(route).field(field).value(*value),
            K::InvalidStep { route, step_m, .. } => {
                n("InvalidStep").route(route).field("step_m").value(*step_m)
            }
            K::InvalidRouteSpeed { route, value } => n("InvalidRouteSpeed")
                .route(route)
                .field("max_speed_mps")
                .value(*value),
            K::InvalidLimit { field, value } => n("InvalidLimit").field(field).value(*value),
            K::InvalidDriveLoop { field, value, .. } => {
                n("InvalidDriveLoop").field(field).value(*value)
            }
            K::DriveLoopStepTooLong { dt_s, .. } => {
                n("DriveLoopStepTooLong").field("dt_s").value(*dt_s)
            }
            K::DriveLoopNoArrival { route, s_m, .. } => {
                n("DriveLoopNoArrival").route(route).s_m(*s_m)
            }
            K::InvalidComfort { field, value } => n("InvalidComfort").field(field).value(*value),
            K::InvalidVehicle { field, value, .. } => {
                n("InvalidVehicle").field(field).value(*value)
            }
            K::InvalidSizing { field, value, .. } => n("InvalidSizing").field(field).value(*value),
            K::SizingVoltages { min_voltage_v, .. } => n("SizingVoltages")
                .field("supercapacitor.min_voltage_v")
                .value(*min_voltage_v),
            K::InvalidDeparture { value, .. } => n("InvalidDeparture")
                .field("fleet.departures")
                .value(*value),
            K::UnknownDepartureRoute { .. } => n("UnknownDepartureRoute").field("fleet.departures"),
            K::SupercapExhausted {
                route,
                s_m,
                capacitance_f,
                ..
            } => n("SupercapExhausted")
                .route(route)
                .field("supercapacitor.capacitance_f")
                .value(*capacitance_f)
                .s_m(*s_m),
            K::SupplyNeverRecharges {
                route, max_power_w, ..
            } => n("SupplyNeverRecharges")
                .route(route)
                .field("supply.max_power_w")
                .value(*max_power_w),
            K::InvalidStateSpeed { value } => {
                n("InvalidStateSpeed").field("speed_mps").value(*value)
            }
            K::ImplausibleState { field, value, .. } => {
                n("ImplausibleState").field(field).value(*value)
            }
            K::NonFiniteBreakdown { field, value } => {
                n("NonFiniteBreakdown").field(field).value(*value)
            }
            K::InvalidParameter { field, value } => {
                n("InvalidParameter").field(field).value(*value)
            }
            K::CurvatureOutsideLossMap {
                route,
                s_m,
                radius_m,
                ..
            } => n("CurvatureOutsideLossMap")
                .route(route)
                .field("radius_m")
                .value(*radius_m)
                .s_m(*s_m)
                .outside_loss_map(),
            K::SpeedOutsideLossMap {
                route,
                s_m,
                speed_mps,
                ..
            } => n("SpeedOutsideLossMap")
                .route(route)
                .field("speed_mps")
                .value(*speed_mps)
                .s_m(*s_m)
                .outside_loss_map(),
            K::StateOutsideLossMap { axis, value, .. } => n("StateOutsideLossMap")
                .field(axis.field())
                .value(*value)
                .outside_loss_map(),
            K::InvalidSpeed {
                route,
                s_m,
                speed_mps,
            } => n("InvalidSpeed")
                .route(route)
                .field("speed_mps")
                .value(*speed_mps)
                .s_m(*s_m),
            K::LossMapFormat { .. } => n("LossMapFormat"),
            K::LossMapShape { .. } => n("LossMapShape"),
            K::Io { .. } => n("Io"),
            K::UnknownPreset { kind, .. } => {
                let named = n("UnknownPreset");
                match *kind {
                    "vehicle" => named.field("vehicle"),
                    "loss map" => named.field("loss_map"),
                    _ => named,
                }
            }
            K::UnknownDrivingMode { .. } => n("UnknownDrivingMode").field("mode"),
            K::TraceBesideMode { route, .. } => n("TraceBesideMode").route(route).field("driving"),
            K::InRoute { route, inner } => Named {
                route: Some(route),
                ..inner.named()
            },
            K::TraceForm { route, .. } => n("TraceForm").route(route).field("speed_trace"),
            K::TraceFile { route, .. } => n("TraceFile").route(route).field("speed_trace"),
            K::TraceCsv { route, .. } => n("TraceCsv").route(route).field("speed_trace"),
            K::TraceLength { route, axis, .. } => n("TraceLength").route(route).field(axis),
            K::TraceTooShort { route, .. } => n("TraceTooShort").route(route),
            K::TraceNonFinite {
                route,
                field,
                value,
                ..
            } => n("TraceNonFinite").route(route).field(field).value(*value),
            K::TraceSpeed { route, value, .. } => n("TraceSpeed")
                .route(route)
                .field("speed_mps")
                .value(*value),
            K::TraceNotIncreasing {
                route,
                field,
                value,
                ..
            } => n("TraceNotIncreasing")
                .route(route)
                .field(field)
                .value(*value),
            K::TraceDistance { route, .. } => n("TraceDistance").route(route),
            K::ProfileLength { route, .. } => n("ProfileLength").route(route),
            K::ProfileNotIncreasing { route, value, .. } => n("ProfileNotIncreasing")
                .route(route)
                .field("time_s")
                .value(*value),
            K::ThreadPool { threads, .. } => {
                n("ThreadPool").field("threads").value(*threads as f64)
            }
            K::InvalidSynthOption { field, value, .. } => {
                n("InvalidSynthOption").field(field).value(*value)
            }
            K::Standstill { route, s0_m, .. } => n("Standstill").route(route).s_m(*s0_m),
            K::GradeTooSteep {
                route,
                at,
                grade_permille,
                ..
            } => {
                let named = n("GradeTooSteep").route(route).value(*grade_permille);
                match at {
                    GradeAt::Element { .. } => named.field("grade_permille"),
                    GradeAt::Waypoints { .. } => named.field("waypoints"),
                }
            }
            K::PodStep { route, problem, .. } => {
                let named = n("PodStep")
                    .route(route)
                    .field(problem.field())
                    .value(problem.value());
                let named = match problem.s_m() {
                    Some(s_m) => named.s_m(s_m),
                    None => named,
                };
                if problem.is_outside_loss_map() {
                    named.outside_loss_map()
                } else {
                    named
                }
            }
            K::UnknownFleetRoute { .. } => n("UnknownFleetRoute").field("route_id"),
            K::DuplicateFleetRoute { .. } => n("DuplicateFleetRoute").field("id"),
            K::UnknownPod { pod, .. } => n("UnknownPod").field("pod").value(*pod as f64),
            K::FleetColumnLength { field, len, .. } => {
                n("FleetColumnLength").field(field).value(*len as f64)
            }
        }
    }
}

/// What an [`Error`] names, for its accessors.
#[derive(Default)]
struct Named<'a> {
    name: &'static str,
    route: Option<&'a RouteId>,
    link: Option<&'a str>,
    field: Option<&'a str>,
    value: Option<f64>,
    s_m: Option<f64>,
    network: bool,
    outside_loss_map: bool,
}

impl<'a> Named<'a> {
    fn of(name: &'static str) -> Named<'a> {
        Named {
            name,
            ..Named::default()
        }
    }

    fn route(self, route: &'a RouteId) -> Named<'a> {
        Named {
            route: Some(route),
            ..self
        }
    }

    fn link(self, link: &'a str) -> Named<'a> {
        Named {
            link: Some(link),
            ..self
        }
    }

    fn field(self, field: &'a str) -> Named<'a> {
        Named {
            field: Some(field),
            ..self
        }
    }

    fn value(self, value: f64) -> Named<'a> {
        Named {
            value: Some(value),
            ..self
        }
    }

    fn s_m(self, s_m: f64) -> Named<'a> {
        Named {
            s_m: Some(s_m),
            ..self
        }
    }

    fn network(self) -> Named<'a> {
        Named {
            network: true,
            ..self
        }
    }

    fn outside_loss_map(self) -> Named<'a> {
        Named {
            outside_loss_map: true,
            ..self
        }
    }
}
