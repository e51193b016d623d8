//! `prt-energy plot INPUT -o DIR`: the paper's figures as SVG (and PNG).
//!
//! `DIR/batch/` holds the batch's figures: `loss-map`, `energy-per-km`,
//! `time-energy`, and `network` when routes follow network links.
//! `DIR/routes/<route>/` holds a route's: `plan`, `curvature`, `speed`,
//! `power`, `traction`, and `grade` (not flat) and `reference` (drive
//! loop). With `--sizing` the batch is sized as `size` sizes it, and
//! `DIR/batch/` gets `envelope` (the F–v envelope and the suggested
//! characteristic) and `load` (the substation's load), each drawn route
//! `sc-deficit` (its supercapacitor's deficit; not without one).
//! Every route gets its own figures up to [`MAX_ROUTES_DRAWN`]
//! routes, or those named by `--route`. Each file is written whole or not
//! at all (a temporary renamed into place).

use std::collections::{BTreeMap, HashMap, HashSet};
use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use prt_core::batch::{self, SettingsOverrides};
use prt_core::geometry::{Geometry, Route, link_ends};
use prt_core::input::RouteSource;
use prt_core::power::Summary;
use prt_core::sizing::{Segments, Sizer, SizingReport, SizingSpec, trace_columns};
use prt_core::{Evaluation, Settings};
use rayon::prelude::*;

use crate::cli::{PlotArgs, PlotFormat};
use crate::plot::batch::LinkUse;
use crate::plot::route::RouteData;
use crate::plot::{self, Figure};
use crate::stop::{self, Written};
use crate::{EXIT_INTERRUPTED, EXIT_ROUTE_FAILED, EXIT_UNUSABLE, say};

/// Without `--route`, a batch of more routes than this gets only the batch's figures.
pub const MAX_ROUTES_DRAWN: usize = 100;

pub fn run(args: PlotArgs) -> Result<u8> {
    let result = plot_all(&args);
    if stop::interrupted() {
        let removed = stop::remove_written();
        say!("interrupted: {}", removed.describe());
        return Ok(EXIT_INTERRUPTED);
    }
    match result {
        Ok(Done::Unusable(message)) => {
            say!("error: {message}");
            Ok(EXIT_UNUSABLE)
        }
        Ok(Done::Written { files, failed }) => {
            if !args.quiet {
                say!("{files} figures in {}", args.output.display());
            }
            Ok(if failed == 0 { 0 } else { EXIT_ROUTE_FAILED })
        }
        Err(e) => {
            stop::remove_written();
            say!("error: {e:#}");
            Ok(EXIT_UNUSABLE)
        }
    }
}

enum Done {
    /// The input, the arguments or the output folder cannot be used: nothing written.
    Unusable(String),
    Written {
        files: usize,
        failed: usize,
    },
}

fn plot_all(args: &PlotArgs) -> Result<Done> {
    let out = &args.output;
    if out.exists() && !out.is_dir() {
        return Ok(Done::Unusable(format!(
            "-o {}: that is a file; plot writes its figures into a folder",
            out.display()
        )));
    }
    let read = RouteSource::open(&args.input, args.config.as_deref()).and_then(|source| {
        let spec = source.sizing.clone();
        Ok((source.into_input()?, spec))
    });
    let (input, spec) = match read {
        Ok(read) => read,
        Err(e) => return Ok(Done::Unusable(e.to_string())),
    };
    // the sizing's spec checked before anything is evaluated
    let sizer = if args.sizing {
        match Sizer::new(spec.unwrap_or_default(), true) {
            Ok(sizer) => Some(sizer),
            Err(e) => return Ok(Done::Unusable(format!("sizing: {e}"))),
        }
    } else {
        None
    };
    let overrides = SettingsOverrides {
        step_m: args.step,
        driving_mode: args.driving,
        ..SettingsOverrides::default()
    };
    let settings = match input.settings.clone().with_overrides(overrides) {
        Ok(s) => s,
        Err(e) => return Ok(Done::Unusable(e.to_string())),
    };
    let routes = input.routes;
    if routes.is_empty() {
        return Ok(Done::Unusable(format!(
            "{}: the batch has no routes, so there is nothing to plot",
            args.input.display()
        )));
    }
    let ids: Vec<&str> = routes
        .iter()
        .map(|r| match r {
            Ok(route) => route.id.as_str(),
            Err((id, _)) => id.as_str(),
        })
        .collect();
    let known: HashSet<&str> = ids.iter().copied().collect();
    let unknown: Vec<&String> = args
        .route
        .iter()
        .filter(|id| !known.contains(id.as_str()))
        .collect();
    if !unknown.is_empty() {
        let some: Vec<&str> = ids.iter().take(5).copied().collect();
        return Ok(Done::Unusable(format!(
            "--route {}: no such route in {} (its {} routes include {}{})",
            unknown
                .iter()
                .map(|s| format!("{s:?}"))
                .collect::<Vec<_>>()
                .join(", "),
            args.input.display(),
            ids.len(),
            some.join(", "),
            if ids.len() > some.len() { ", ..." } else { "" }
        )));
    }
    let pool = batch::thread_pool(None).map_err(|e| anyhow::anyhow!("{e}"))?;
    let outcomes = pool.install(|| batch::evaluate_all(&routes, &settings, false));
    let mut failed = 0usize;
    for (i, o) in outcomes.iter().enumerate() {
        if let Err(e) = &o.result {
            say!("error: route {:?} (index {i}): {e}", o.route_id);
            failed += 1;
        }
    }
    let summaries: HashMap<&str, &Summary> = outcomes
        .iter()
        .filter_map(|o| {
            o.result
                .as_ref()
                .ok()
                .map(|e| (o.route_id.as_str(), &e.summary))
        })
        .collect();
    let wanted: HashSet<&str> = if !args.route.is_empty() {
        args.route.iter().map(String::as_str).collect()
    } else if routes.len() <= MAX_ROUTES_DRAWN {
        ids.iter().copied().collect()
    } else {
        say!(
            "note: {} routes: only the batch's figures are drawn; name routes with --route for theirs",
            routes.len()
        );
        HashSet::new()
    };
    let ok_routes: Vec<&Route> = routes.iter().filter_map(|r| r.as_ref().ok()).collect();
    let sizing = match sizer {
        Some(sizer) => match size_batch(&pool, sizer, &routes, &settings, &summaries) {
            Ok((report, spec, sizing_failed)) => {
                failed += sizing_failed;
                Some((report, spec))
            }
            Err(message) => return Ok(Done::Unusable(message)),
        },
        None => None,
    };
    if let Some((_, spec)) = &sizing
        && spec.supercapacitor.is_none()
        && !wanted.is_empty()
    {
        say!("note: the sizing has no supercapacitor, so no route gets an sc-deficit figure");
    }
    let sized_spec = sizing.as_ref().map(|(_, spec)| spec);

    // every figure, drawn on the pool
    let route_figures: Vec<(String, Result<Vec<Figure>>)> = pool.install(|| {
        ok_routes
            .par_iter()
            .filter(|r| wanted.contains(r.id.as_str()) && summaries.contains_key(r.id.as_str()))
            .map(|r| (r.id.clone(), route_figures(r, &settings, sized_spec)))
            .collect()
    });
    let mut batch_figures = vec![Figure {
        name: "loss-map".into(),
        svg: plot::batch::loss_map(&settings.loss_map).svg()?,
    }];
    let ok: Vec<&Summary> = outcomes
        .iter()
        .filter_map(|o| o.result.as_ref().ok().map(|e| &e.summary))
        .collect();
    if !ok.is_empty() {
        batch_figures.push(Figure {
            name: "energy-per-km".into(),
            svg: plot::batch::energy_histogram(&ok)?,
        });
        batch_figures.push(Figure {
            name: "time-energy".into(),
            svg: plot::batch::time_energy(&ok)?,
        });
    }
    if let Some((report, _)) = &sizing {
        batch_figures.extend(sizing_figures(report)?);
    }
    let chains: Vec<&Route> = ok_routes
        .iter()
        .copied()
        .filter(|r| {
            matches!(r.geometry, Geometry::Chain(_)) && summaries.contains_key(r.id.as_str())
        })
        .collect();
    if !chains.is_empty() {
        let (links, stations) = network_use(&pool, &chains, &summaries, settings.step_m)?;
        batch_figures.push(Figure {
            name: "network".into(),
            svg: plot::batch::network(&links, &stations)?,
        });
    }

    // then the files, in input order
    let png = args.format == PlotFormat::Png;
    let mut files = 0usize;
    let batch_dir = out.join("batch");
    create_dir(&batch_dir)?;
    for f in &batch_figures {
        files += write_figure(&batch_dir, f, png)?;
    }
    let mut stems = Stems::default();
    for (id, figures) in route_figures {
        match figures {
            Ok(figures) => {
                let dir = out.join("routes").join(stems.take(&id));
                create_dir(&dir)?;
                for f in &figures {
                    files += write_figure(&dir, f, png)?;
                }
            }
            Err(e) => {
                say!("error: route {id:?}: {e:#}");
                failed += 1;
            }
        }
    }
    Ok(Done::Written { files, failed })
}

/// A route's figures, from its evaluation with a trace and its sampled
/// plan; with a sizing that has a supercapacitor, its deficit too (not for
/// a route that cannot be sized: the sizing said why).
fn route_figures(
    route: &Route,
    settings: &Settings,
    sizing: Option<&SizingSpec>,
) -> Result<Vec<Figure>> {
    let Evaluation { summary, trace, .. } = prt_core::evaluate_as_given(route, settings, true)?;
    let trace = trace.context("the evaluation gave no trace")?;
    let track = route.sample(settings.step_m)?;
    let mut figures = plot::route::figures(&RouteData {
        track: &track,
        trace: &trace,
        summary: &summary,
        limits: &settings.limits,
    })?;
    if let Some(spec) = sizing
        && let Some(sc) = &spec.supercapacitor
        && let Ok(segments) = Segments::of(&trace, &route.id)
    {
        let columns = trace_columns(&segments, spec);
        figures.push(Figure {
            name: "sc-deficit".into(),
            svg: plot::sizing::sc_deficit(
                &route.id,
                &trace.t_s,
                &columns.sc_deficit_j,
                &spec.supply,
                sc,
            )
            .svg()?,
        });
    }
    Ok(figures)
}

/// The batch sized as `size` sizes it, on the pool: its report, the spec it
/// was sized with, and how many routes that evaluated could not be sized
/// (each said on stderr); `Err` with the message when the sizing as a
/// whole cannot be had (departures naming a route the batch lacks).
fn size_batch(
    pool: &rayon::ThreadPool,
    mut sizer: Sizer,
    routes: &[prt_core::network::ParsedRoute],
    settings: &Settings,
    evaluated: &HashMap<&str, &Summary>,
) -> std::result::Result<(SizingReport, SizingSpec, usize), String> {
    let going = || !stop::interrupted();
    let sized = pool.install(|| sizer.size(routes, settings, &going));
    let mut failed = 0;
    for s in &sized {
        // a route that did not evaluate has been reported already
        if let Err(e) = &s.result
            && evaluated.contains_key(s.route_id.as_str())
        {
            say!(
                "error: route {:?} (index {}): sizing: {e}",
                s.route_id,
                s.index
            );
            failed += 1;
        }
    }
    let spec = sizer.spec().clone();
    let report = sizer.finish().map_err(|e| format!("sizing: {e}"))?;
    Ok((report, spec, failed))
}

/// The batch's sizing figures: the envelope and the load, where there is
/// something to draw.
fn sizing_figures(report: &SizingReport) -> Result<Vec<Figure>> {
    let mut out = Vec::new();
    if let Some(rows) = &report.envelope
        && rows.iter().any(|r| r.segments > 0)
    {
        out.push(Figure {
            name: "envelope".into(),
            svg: plot::sizing::envelope(rows, &report.batch).svg()?,
        });
    }
    if report.fleet.load.pods > 0 {
        out.push(Figure {
            name: "load".into(),
            svg: plot::sizing::load(&report.load.rows(), &report.fleet.load).svg()?,
        });
    }
    Ok(out)
}

/// The links by id, and the stations' places.
type NetworkUse = (BTreeMap<String, LinkUse>, Vec<(f64, f64)>);

/// Each link's polyline (from the first route over it) and the energy per
/// km of every route over it; the stations (the routes' ends).
fn network_use(
    pool: &rayon::ThreadPool,
    chains: &[&Route],
    summaries: &HashMap<&str, &Summary>,
    step_m: f64,
) -> Result<NetworkUse> {
    // sampled in plan on the pool; a route whose links cannot be split is left out
    let sampled: Vec<_> = pool.install(|| {
        chains
            .par_iter()
            .map(|r| {
                let Geometry::Chain(links) = &r.geometry else {
                    return None;
                };
                let track = r.sample(step_m.max(1.0)).ok()?;
                let mut parts = Vec::with_capacity(links.len());
                let mut start = 0.0;
                for link in links {
                    let (_, _, length) = link_ends(link).ok()?;
                    let end = start + length;
                    let points: Vec<(f64, f64)> = track
                        .s_m
                        .iter()
                        .zip(track.x_m.iter().zip(&track.y_m))
                        .filter(|(s, _)| **s >= start - 1e-6 && **s <= end + 1e-6)
                        .map(|(_, (&x, &y))| (x, y))
                        .collect();
                    parts.push((link.id.clone(), points));
                    start = end;
                }
                let ends = (
                    (*track.x_m.first()?, *track.y_m.first()?),
                    (*track.x_m.last()?, *track.y_m.last()?),
                );
                Some((r.id.as_str(), parts, ends))
            })
            .collect()
    });
    let mut links: BTreeMap<String, LinkUse> = BTreeMap::new();
    let mut stations: Vec<(f64, f64)> = Vec::new();
    let mut seen: HashSet<(i64, i64)> = HashSet::new();
    for (id, parts, (a, b)) in sampled.into_iter().flatten() {
        let Some(s) = summaries.get(id) else { continue };
        let per_km = if s.length_m > 0.0 {
            s.energy_net_j / s.length_m
        } else {
            continue;
        };
        for (link, points) in parts {
            let usage = links.entry(link).or_default();
            if usage.points.len() < 2 {
                usage.points = points;
            }
            usage.kj_per_km.push(per_km);
        }
        for p in [a, b] {
            // one mark per place (to a decimetre)
            if seen.insert(((p.0 * 10.0).round() as i64, (p.1 * 10.0).round() as i64)) {
                stations.push(p);
            }
        }
    }
    Ok((links, stations))
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))
}

/// Writes `f` into `dir` as SVG (and PNG): the number of files written.
fn write_figure(dir: &Path, f: &Figure, png: bool) -> Result<usize> {
    stop::check_io()?;
    write_file(&dir.join(format!("{}.svg", f.name)), f.svg.as_bytes())?;
    if png {
        let bytes = plot::png::to_png(&f.svg)
            .with_context(|| format!("cannot render {}", dir.join(&f.name).display()))?;
        write_file(&dir.join(format!("{}.png", f.name)), &bytes)?;
        return Ok(2);
    }
    Ok(1)
}

/// Writes `path` whole or not at all: a temporary beside it, renamed into
/// place. Unlike `output::AtomicFile` it is not synced to the disk first: a
/// figure is cheap to draw again, and a sync per file made the 90-route
/// network example (538 files) take 11 s instead of 1.
fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(what) = crate::output::not_regular(path) {
        anyhow::bail!("cannot write {}: it is {what}", path.display());
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let file = stop::with_registry(|r| {
        let file = tempfile::Builder::new()
            .prefix(".plot.")
            .suffix(".partial")
            .tempfile_in(dir)?;
        r.add_temporary(file.path());
        Ok::<_, std::io::Error>(file)
    })
    .with_context(|| format!("cannot write {}", path.display()))?;
    let temporary = file.path().to_owned();
    let mut file = file;
    let written = file
        .write_all(bytes)
        .with_context(|| format!("cannot write {}", path.display()));
    // the temporary goes as `file` drops, if it is not moved into place
    stop::with_registry(|r| {
        let moved = written.and_then(|()| {
            stop::check_io()?;
            file.persist(path)
                .map(drop)
                .map_err(|e| e.error)
                .with_context(|| format!("cannot move {} into place", path.display()))
        });
        r.forget_temporary(&temporary);
        if moved.is_ok() {
            r.add_committed(path, Written::Output);
        }
        moved
    })
}

/// Folder names for route ids: the id with only `[A-Za-z0-9._-]` kept
/// (others become `_`), and `~2`, `~3`, ... when two ids clean alike.
#[derive(Default)]
struct Stems {
    used: HashSet<String>,
}

impl Stems {
    fn take(&mut self, id: &str) -> String {
        let mut stem: String = id
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "._-".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .take(100)
            .collect();
        if stem.is_empty() || stem.starts_with('.') {
            stem.insert(0, '_');
        }
        let mut name = stem.clone();
        let mut n = 1;
        while !self.used.insert(name.clone()) {
            n += 1;
            name = format!("{stem}~{n}");
        }
        name
    }
}
