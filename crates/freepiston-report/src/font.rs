//! The embedded font (DejaVu Sans), registered once with plotters.

use std::sync::OnceLock;

/// DejaVu Sans 2.37, see `assets/LICENSE-DejaVuSans.txt`.
static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The family name under which the font is registered. It is plotters'
/// `FontFamily::SansSerif`, which is also what plotters uses for any text
/// whose font is not set explicitly, and what the SVG output names in
/// `font-family`.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the embedded font with plotters (once per process) and reports
/// whether that worked. No system font is ever looked up: the `ab_glyph`
/// backend only knows registered fonts.
pub(crate) fn ensure_registered() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FAMILY, plotters::style::FontStyle::Normal, DEJAVU_SANS)
                .map_err(|_| "the embedded DejaVu Sans font could not be parsed".to_string())
        })
        .clone()
}
