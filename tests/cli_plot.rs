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
    let x = pixmap.width() / 2;
    let rows: Vec<u32> = (0..pixmap.height())
        .filter(|&y| rgb(&pixmap, x, y) == DRIVEN_RGB)
        .collect();
    assert!(!rows.is_empty(), "no driven-speed pixel in column {x}");
    let centre = rows.iter().map(|&y| y as f64 + 0.5).sum::<f64>() / rows.len() as f64;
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
