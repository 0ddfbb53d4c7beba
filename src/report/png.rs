//! PNG copies of a folder's figures, for slides and papers (`record.png = true`): each
//! `NAME.svg` is rendered by resvg to `NAME.png` beside it at [`SCALE`] times its size, its
//! text in the machine's first sans-serif font (DejaVu Sans when it is there). The SVG stays
//! the figure; the PNG is its picture.

use std::path::{Path, PathBuf};

use resvg::{tiny_skia, usvg};

use super::plots::PlotError;

/// Pixels of the PNG per pixel of the SVG: a 900 × 600 chart becomes 1800 × 1200.
pub const SCALE: f32 = 2.0;

/// Renders SVG figures to PNG with the fonts it found.
pub struct Renderer {
    fonts: usvg::FontdbResolver,
    family: String,
}

impl Renderer {
    /// Finds the system's fonts; an error when there is no sans-serif one to draw text with,
    /// rather than PNGs without their labels.
    pub fn new() -> Result<Self, String> {
        let mut db = usvg::fontdb::Database::new();
        db.load_system_fonts();
        let families: Vec<String> = db
            .faces()
            .flat_map(|face| face.families.iter().map(|(name, _)| name.clone()))
            .collect();
        let family = ["DejaVu Sans", "Liberation Sans", "Noto Sans"]
            .iter()
            .map(|name| name.to_string())
            .find(|name| families.contains(name))
            .or_else(|| families.iter().find(|f| f.contains("Sans")).cloned())
            .ok_or_else(|| {
                "no sans-serif font is installed to draw the figures' text (record.png); \
                 install one (Debian: fonts-dejavu-core) or set record.png = false"
                    .to_string()
            })?;
        db.set_sans_serif_family(&family);
        db.set_serif_family(&family);
        Ok(Renderer {
            fonts: usvg::FontdbResolver::new(move || db),
            family,
        })
    }

    /// Renders the SVG file `svg` to `png`, whole or not at all.
    pub fn render(&self, svg: &Path, png: &Path) -> Result<(), PlotError> {
        let fail = |message: String| PlotError {
            path: png.display().to_string(),
            message,
        };
        let data =
            std::fs::read(svg).map_err(|e| fail(format!("cannot read {}: {e}", svg.display())))?;
        let options = usvg::Options {
            font_family: self.family.clone(),
            ..usvg::Options::default()
        };
        let resolvers = usvg::Resolvers {
            font: &self.fonts,
            ..usvg::Resolvers::default()
        };
        let tree = usvg::Tree::from_data(&data, &options, &resolvers)
            .map_err(|e| fail(format!("{} is not an SVG resvg reads: {e}", svg.display())))?;
        let size = tree
            .size()
            .to_int_size()
            .scale_by(SCALE)
            .ok_or_else(|| fail(format!("{} has no size", svg.display())))?;
        let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
            .ok_or_else(|| fail(format!("{} is too large to render", svg.display())))?;
        pixmap.fill(tiny_skia::Color::WHITE);
        resvg::render(
            &tree,
            tiny_skia::Transform::from_scale(SCALE, SCALE),
            &mut pixmap.as_mut(),
        );
        let bytes = pixmap.encode_png().map_err(|e| fail(e.to_string()))?;
        super::whole::write_whole(png, &bytes).map_err(|(path, e)| PlotError {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }
}

/// Renders every `*.svg` in folder `dir` (not its subfolders) to a PNG beside it, in name
/// order; returns the PNGs written.
pub fn render_folder(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let fail = |message: String| PlotError {
        path: dir.display().to_string(),
        message,
    };
    let mut figures: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| fail(e.to_string()))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| path.is_file() && path.extension().is_some_and(|e| e == "svg"))
        .collect();
    figures.sort();
    if figures.is_empty() {
        return Ok(Vec::new());
    }
    let renderer = Renderer::new().map_err(fail)?;
    figures
        .iter()
        .map(|svg| {
            let png = svg.with_extension("png");
            renderer.render(svg, &png).map(|()| png)
        })
        .collect()
}
