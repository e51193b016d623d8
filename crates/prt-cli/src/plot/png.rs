//! The PNG copy of a figure: its SVG rendered by resvg at 1 px per SVG
//! unit, every text in DejaVu Sans from `assets/DejaVuSans.ttf` (compiled
//! in, so no system font is looked for or needed).

use std::sync::{Arc, OnceLock};

use anyhow::{Context, Result, anyhow};
use resvg::{tiny_skia, usvg};

/// DejaVu Sans, Book (the Bitstream Vera licence: `assets/DejaVuSans.LICENSE`).
pub const FONT_TTF: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The font's family name, which every generic family maps to.
const FAMILY: &str = "DejaVu Sans";

fn fonts() -> Arc<usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            db.load_font_data(FONT_TTF.to_vec());
            db.set_sans_serif_family(FAMILY);
            db.set_serif_family(FAMILY);
            db.set_monospace_family(FAMILY);
            Arc::new(db)
        })
        .clone()
}

/// The SVG parsed as resvg reads it, with the bundled font.
pub fn parse(svg: &str) -> Result<usvg::Tree> {
    let options = usvg::Options {
        font_family: FAMILY.into(),
        fontdb: fonts(),
        ..usvg::Options::default()
    };
    usvg::Tree::from_str(svg, &options).context("the figure's SVG does not parse")
}

/// The figure as pixels, its size as the SVG says.
pub fn render(svg: &str) -> Result<tiny_skia::Pixmap> {
    let tree = parse(svg)?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| anyhow!("the figure has no pixels ({size:?})"))?;
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    Ok(pixmap)
}

/// The figure as PNG bytes.
pub fn to_png(svg: &str) -> Result<Vec<u8>> {
    render(svg)?
        .encode_png()
        .context("cannot encode the figure as PNG")
}
