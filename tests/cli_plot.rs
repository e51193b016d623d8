//! `prt-energy plot`: the figures it writes, rendered to pixels, and its
//! errors for unusable input.
//!
//! Each SVG is rendered with resvg (the CLI's own dependency) and the
//! bundled font. Where the 10 m/s tick lies is read from the SVG itself:
//! plotters writes each y tick label as a `<text text-anchor="end">` whose
//! `y` is the tick's pixel row (centred there with `dy="0.5ex"`), so the
//! test takes the label "10" and its `y`, independent of how the chart
//! chose its range. The driven speed's curve is then found in the pixels
//! by its colour (Okabe–Ito blue, 0 114 178) in the middle column of the
//! plot, where a 500 m straight at 10 m/s is at its flat top.

mod cli_support;

use std::path::Path;

use cli_support::{bin, example, run, write};
use resvg::{tiny_skia, usvg};

const FONT: &[u8] = include_bytes!("../crates/prt-cli/assets/DejaVuSans.ttf");

/// The driven speed's colour in the speed figure.
const DRIVEN_RGB: (u8, u8, u8) = (0, 114, 178);

/// The suggested characteristic's colour in the envelope figure (Okabe–Ito vermillion).
const CHARACTERISTIC_RGB: (u8, u8, u8) = (213, 94, 0);

fn render(path: &Path) -> tiny_skia::Pixmap {
    let text = std::fs::read_to_string(path).unwrap();
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(FONT.to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    let options = usvg::Options {
        fontdb: std::sync::Arc::new(db),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(&text, &options)
        .unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap
}

fn rgb(p: &tiny_skia::Pixmap, x: u32, y: u32) -> (u8, u8, u8) {
    let c = p.pixel(x, y).unwrap().demultiply();
    (c.red(), c.green(), c.blue())
}

/// Pixels that are not white in the middle of the figure (the plot area).
fn inked_in_middle(p: &tiny_skia::Pixmap) -> usize {
    let (w, h) = (p.width(), p.height());
    let mut n = 0;
    for y in h / 5..h * 4 / 5 {
        for x in w / 5..w * 4 / 5 {
            if rgb(p, x, y) != (255, 255, 255) {
                n += 1;
            }
        }
    }
    n
}

/// The `y` of the y-axis tick label whose text is `label`.
fn tick_row(svg: &str, label: &str) -> f64 {
    let doc = usvg::roxmltree::Document::parse(svg).unwrap();
    let node = doc
        .descendants()
        .find(|n| {
            n.has_tag_name("text")
                && n.attribute("text-anchor") == Some("end")
                && n.text().map(str::trim) == Some(label)
        })
        .unwrap_or_else(|| panic!("no y tick labelled {label}"));
    node.attribute("y").unwrap().parse().unwrap()
}

/// The `x` of the x-axis tick label whose text is `label`: plotters
/// centres it on its tick (`text-anchor="middle"`, pushed below the axis
/// by `dy="0.76em"`).
fn tick_column(svg: &str, label: &str) -> f64 {
    let doc = usvg::roxmltree::Document::parse(svg).unwrap();
    let node = doc
        .descendants()
        .find(|n| {
            n.has_tag_name("text")
                && n.attribute("text-anchor") == Some("middle")
                && n.attribute("dy") == Some("0.76em")
                && n.attribute("transform").is_none()
                && n.text().map(str::trim) == Some(label)
        })
        .unwrap_or_else(|| panic!("no x tick labelled {label}"));
    node.attribute("x").unwrap().parse().unwrap()
}

/// The mean row of the pixels of `colour` in column `x`.
fn colour_row(p: &tiny_skia::Pixmap, x: u32, colour: (u8, u8, u8)) -> f64 {
    let rows: Vec<u32> = (0..p.height())
        .filter(|&y| rgb(p, x, y) == colour)
        .collect();
    assert!(!rows.is_empty(), "no pixel of {colour:?} in column {x}");
    rows.iter().map(|&y| y as f64 + 0.5).sum::<f64>() / rows.len() as f64
}

fn straight_input(dir: &Path) -> std::path::PathBuf {
    write(
        dir,
        "straight.json",
        r#"{"routes": [{"id": "straight-500", "max_speed_mps": 10,
            "elements": [{"type": "line", "length_m": 500}]}]}"#,
    )
}

#[test]
fn the_flat_top_of_a_straight_lies_on_the_10_mps_tick() {
    let dir = tempfile::tempdir().unwrap();
    let input = straight_input(dir.path());
    let out = dir.path().join("figs");
    let (code, _, err) = run(bin().arg("plot").arg(&input).arg("-o").arg(&out));
    assert_eq!(code, 0, "{err}");
    let speed = out.join("routes/straight-500/speed.svg");
    let svg = std::fs::read_to_string(&speed).unwrap();
    let tick_y = tick_row(&svg, "10");
    let pixmap = render(&speed);
    let centre = colour_row(&pixmap, pixmap.width() / 2, DRIVEN_RGB);
    assert!(
        (centre - tick_y).abs() <= 2.0,
        "flat top at row {centre}, the 10 m/s tick at {tick_y}"
    );
}

#[test]
fn every_figure_parses_and_is_not_blank() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let (code, _, err) = run(bin()
        .arg("plot")
        .arg(example("paper-test-section.json"))
        .arg("-o")
        .arg(&out)
        .args(["--format", "png"]));
    assert_eq!(code, 0, "{err}");
    let mut seen = Vec::new();
    for sub in ["batch", "routes/paper-test-section"] {
        for entry in std::fs::read_dir(out.join(sub)).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            if name.ends_with(".svg") {
                let pixmap = render(&path);
                assert!(inked_in_middle(&pixmap) > 500, "{name} is blank");
                assert!(path.with_extension("png").is_file(), "no PNG beside {name}");
                seen.push(format!("{sub}/{name}"));
            }
        }
    }
    seen.sort();
    for want in [
        "batch/energy-per-km.svg",
        "batch/loss-map.svg",
        "batch/time-energy.svg",
        "routes/paper-test-section/curvature.svg",
        "routes/paper-test-section/plan.svg",
        "routes/paper-test-section/power.svg",
        "routes/paper-test-section/speed.svg",
        "routes/paper-test-section/traction.svg",
    ] {
        assert!(
            seen.iter().any(|s| s == want),
            "{want} missing from {seen:?}"
        );
    }
    // the sizing's figures only when asked for
    assert!(!out.join("batch/envelope.svg").exists());
    assert!(
        !out.join("routes/paper-test-section/sc-deficit.svg")
            .exists()
    );
    // the PNG is a real PNG, text and all
    let png = tiny_skia::Pixmap::load_png(out.join("batch/loss-map.png")).unwrap();
    assert!(inked_in_middle(&png) > 500);
}

#[test]
fn a_network_gets_its_plan_and_only_named_routes_their_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let started = std::time::Instant::now();
    let (code, _, err) = run(bin()
        .arg("plot")
        .arg(example("network.json"))
        .arg("-o")
        .arg(&out));
    assert_eq!(code, 0, "{err}");
    let network = out.join("batch/network.svg");
    assert!(inked_in_middle(&render(&network)) > 500);
    let routes = std::fs::read_dir(out.join("routes")).unwrap().count();
    assert!(routes > 1, "{routes} route folders");
    eprintln!("network example: {:?}", started.elapsed());
}

#[test]
fn an_unknown_route_id_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let input = straight_input(dir.path());
    let out = dir.path().join("figs");
    let (code, _, err) = run(bin()
        .arg("plot")
        .arg(&input)
        .arg("-o")
        .arg(&out)
        .args(["--route", "no-such-route"]));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--route \"no-such-route\": no such route"),
        "{err}"
    );
    assert!(
        err.contains("straight-500"),
        "the message names the routes there: {err}"
    );
    assert!(!out.exists());
}

#[test]
fn an_output_path_that_is_a_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let input = straight_input(dir.path());
    let file = write(dir.path(), "figs", "not a folder");
    let (code, _, err) = run(bin().arg("plot").arg(&input).arg("-o").arg(&file));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("that is a file"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}

#[test]
fn an_empty_batch_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "empty.json", r#"{"routes": []}"#);
    let out = dir.path().join("figs");
    let (code, _, err) = run(bin().arg("plot").arg(&input).arg("-o").arg(&out));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("the batch has no routes"), "{err}");
    assert!(!out.exists());
}

#[test]
fn the_sizing_figures_parse_and_are_not_blank() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let (code, _, err) = run(bin()
        .arg("plot")
        .arg(example("paper-test-section.json"))
        .arg("-o")
        .arg(&out)
        .arg("--sizing"));
    assert_eq!(code, 0, "{err}");
    for name in [
        "batch/envelope.svg",
        "batch/load.svg",
        "routes/paper-test-section/sc-deficit.svg",
    ] {
        let path = out.join(name);
        assert!(path.is_file(), "{name} missing");
        assert!(inked_in_middle(&render(&path)) > 500, "{name} is blank");
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(
            ["(m/s)", "(kN)", "(kW)", "(kJ)", "(s)"]
                .iter()
                .any(|unit| svg.contains(unit)),
            "{name}: no axis with a unit"
        );
        assert!(svg.contains("paper-test-section") || !name.starts_with("routes/"));
    }
}

/// The suggested characteristic F(v) = min(rated_force_n, rated_power_w /
/// v) is flat at rated_force_n below the base speed: at 2 m/s (a column
/// just past the tick, clear of the envelope's bin edge) it lies where
/// rated_force_n falls between the 0 and 1 kN ticks, within 2 px. The
/// rating is the one `size` reports for the same input.
#[test]
fn the_characteristic_is_flat_at_the_rated_force() {
    let dir = tempfile::tempdir().unwrap();
    let input = straight_input(dir.path());
    let json = dir.path().join("size.json");
    let (code, _, err) = run(bin()
        .arg("size")
        .arg(&input)
        .arg("--json")
        .arg(&json)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rated_kn = v["batch"]["rated_force_n"]["value"].as_f64().unwrap() / 1e3;
    let base_mps = v["batch"]["base_speed_mps"].as_f64().unwrap();
    assert!(
        base_mps > 3.0,
        "base speed {base_mps} m/s: no flat part at 2 m/s"
    );

    let out = dir.path().join("figs");
    let (code, _, err) = run(bin()
        .arg("plot")
        .arg(&input)
        .arg("-o")
        .arg(&out)
        .arg("--sizing"));
    assert_eq!(code, 0, "{err}");
    let envelope = out.join("batch/envelope.svg");
    let svg = std::fs::read_to_string(&envelope).unwrap();
    let (zero_y, one_y) = (tick_row(&svg, "0"), tick_row(&svg, "1"));
    let want_y = zero_y + (one_y - zero_y) * rated_kn;
    let x = tick_column(&svg, "2") + 6.0;
    let pixmap = render(&envelope);
    let got_y = colour_row(&pixmap, x as u32, CHARACTERISTIC_RGB);
    eprintln!("characteristic at row {got_y}, {rated_kn} kN at {want_y}");
    assert!(
        (got_y - want_y).abs() <= 2.0,
        "characteristic at row {got_y}, {rated_kn} kN at {want_y}"
    );
}

#[test]
fn a_sizing_that_cannot_be_had_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "bad-sizing.json",
        r#"{"routes": [{"id": "a", "elements": [{"type": "line", "length_m": 100}]}],
            "sizing": {"fleet": {"departures": [{"route": "nowhere", "t_s": 0}]}}}"#,
    );
    let out = dir.path().join("figs");
    let (code, _, err) = run(bin()
        .arg("plot")
        .arg(&input)
        .arg("-o")
        .arg(&out)
        .arg("--sizing"));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("sizing:") && err.contains("\"nowhere\""),
        "{err}"
    );
    assert!(!out.exists());
}
