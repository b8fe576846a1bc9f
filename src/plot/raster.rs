//! PNG pictures of figures: the figure's SVG document rasterised (resvg), so that the PNG and
//! the SVG are one picture in two encodings. Plotters' own bitmap backend draws thick lines as
//! polygons whose mitred corners can shoot far out of their panel, and cannot clip; resvg
//! strokes lines as SVG viewers do and honours the SVG's clip paths.
//!
//! Text is set in the font [`system_font`] finds (and its bold sibling for titles), loaded from
//! the file system once per process: `sans-serif` in the SVG means that font. Without one the
//! PNG is still written, without any text.

use std::sync::{Arc, OnceLock};

use resvg::{tiny_skia, usvg};

use super::figure::PlotError;
use super::text::{bold_sibling, system_font};

/// The fonts text is set in: the system font and its bold sibling, `sans-serif` mapped to the
/// system font's family. Empty when no system font was found.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            if let Some(regular) = system_font() {
                let files = std::iter::once(regular.to_path_buf()).chain(bold_sibling(regular));
                for file in files {
                    if let Ok(bytes) = std::fs::read(&file) {
                        db.load_font_data(bytes);
                    }
                }
                let family = db
                    .faces()
                    .next()
                    .and_then(|f| f.families.first())
                    .map(|(name, _)| name.clone());
                if let Some(family) = family {
                    db.set_sans_serif_family(family);
                }
            }
            Arc::new(db)
        })
        .clone()
}

/// The SVG document `svg` of `size` pixels as 8-bit RGB pixels, row by row, on white.
pub(super) fn rasterise(svg: &str, size: (u32, u32), text: bool) -> Result<Vec<u8>, PlotError> {
    let err = |message: String| PlotError::Render {
        format: "PNG",
        message,
    };
    let options = usvg::Options {
        fontdb: if text {
            fonts()
        } else {
            Arc::new(usvg::fontdb::Database::new())
        },
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| err(e.to_string()))?;
    let mut pixmap = tiny_skia::Pixmap::new(size.0, size.1)
        .ok_or_else(|| err(format!("cannot make a {}×{} picture", size.0, size.1)))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    // Opaque everywhere (drawn on white): the premultiplied colour channels are the colours.
    Ok(pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect())
}
