//! A wrapper around plotters' bitmap backend that fixes two rendering
//! problems of plotters 0.3.7 for publication plots.

use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// How far (as a fraction of plotters' font size) text is moved down. The
/// `ab_glyph` text renderer puts the baseline half a font size below the
/// anchor, about a seventh of the size higher than the layout box plotters
/// aligns with (and than the SVG backend draws it), so tick labels sat
/// visibly above their ticks and legend text above its icons.
const TEXT_NUDGE: f64 = 0.15;

/// Bitmap-backend wrapper:
///
/// * thick paths are drawn segment by segment with round joins: plotters
///   fills a whole thick polyline as one polygon, which leaves holes wherever
///   the line overlaps itself (a p–V loop, a curve traced back and forth);
/// * text is moved down by [`TEXT_NUDGE`] so that it is centred on its
///   anchor like in the SVG output.
///
/// Everything else is passed through unchanged.
pub(crate) struct Raster<DB>(pub DB);

type Res<E> = Result<(), DrawingErrorKind<E>>;

impl<DB: DrawingBackend> DrawingBackend for Raster<DB> {
    type ErrorType = DB::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Res<Self::ErrorType> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Res<Self::ErrorType> {
        self.0.present()
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Res<Self::ErrorType> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Res<Self::ErrorType> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Res<Self::ErrorType> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Res<Self::ErrorType> {
        let width = style.stroke_width();
        if width <= 1 || style.color().alpha == 0.0 {
            return self.0.draw_path(path, style);
        }
        let mut points: Vec<BackendCoord> = Vec::new();
        for p in path {
            if points.last() != Some(&p) {
                points.push(p);
            }
        }
        for w in points.windows(2) {
            self.0.draw_line(w[0], w[1], style)?;
        }
        if points.len() > 2 {
            let r = width / 2;
            for &p in &points[1..points.len() - 1] {
                self.0.draw_circle(p, r, style, true)?;
            }
        }
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Res<Self::ErrorType> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Res<Self::ErrorType> {
        self.0.fill_polygon(vert, style)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Res<Self::ErrorType> {
        let d = (style.size() * TEXT_NUDGE).round() as i32;
        let (dx, dy) = style.transform().transform(0, d);
        self.0.draw_text(text, style, (pos.0 + dx, pos.1 + dy))
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.0.estimate_text_size(text, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Res<Self::ErrorType> {
        self.0.blit_bitmap(pos, size, src)
    }
}
