//! A packing drawn as its discs (`dem2d packing --svg`): every element a circle of its own
//! radius, shaded by it, in the box, so that the order of a packing (the hexagonal domains of
//! discs of one size, their absence in a polydisperse one) can be seen.

use std::fmt::Write as _;

use crate::scene::packing::Radii;

/// The SVG of the elements at `centres` of radii `radii` in a box of width `width` (m), the
/// box `pixels` wide.
pub fn svg(centres: &[[f64; 2]], radii: Radii, width: f64, pixels: f64) -> String {
    let top = (0..centres.len())
        .map(|k| centres[k][1] + radii.of(k))
        .fold(0.0, f64::max);
    let scale = pixels / width;
    let (w, h) = (pixels, top * scale);
    let (low, high) = (radii.smallest(), radii.largest());
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" \
         viewBox=\"0 0 {w:.1} {h:.1}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    for (k, &[x, y]) in centres.iter().enumerate() {
        let r = radii.of(k);
        // Light grey for the smallest, dark blue for the largest.
        let share = if high > low {
            (r - low) / (high - low)
        } else {
            0.5
        };
        let [red, green, blue] = [
            (200.0 - 170.0 * share) as u8,
            (200.0 - 120.0 * share) as u8,
            (210.0 - 40.0 * share) as u8,
        ];
        let _ = writeln!(
            out,
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\" fill=\"rgb({red},{green},{blue})\" \
             stroke=\"black\" stroke-width=\"0.3\"/>",
            x * scale,
            h - y * scale,
            r * scale
        );
    }
    out.push_str("</svg>\n");
    out
}
