//! Flat-shaded software rendering of meshes into an RGB image, like the
//! paper's figures: no GPU, no window, deterministic output.
//!
//! Orthographic camera given by azimuth and elevation; one framing shared by
//! all panels (so before/after pictures line up); per-face Lambert shading
//! with the light at the camera (two-sided); an f64 depth buffer; optional
//! edge overlay, coloured faces, marked vertices and highlighted edges;
//! titles in an 8×8 bitmap font. Encoding the image (PNG) is the caller's
//! job: the crate does no I/O.
//!
//! A crate of its own, so that the algorithm crate `meshfilter` carries no
//! picture code (like pmp's `pmp_vis` beside `pmp`).

use glam::DVec3;
use meshfilter::Mesh;

/// An RGB image, row-major from the top-left corner.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width × height` pixels.
    pub pixels: Vec<[u8; 3]>,
}

impl Image {
    /// An image filled with `color`.
    pub fn new(width: usize, height: usize, color: [u8; 3]) -> Self {
        Self {
            width,
            height,
            pixels: vec![color; width * height],
        }
    }

    /// Sets a pixel if it is inside the image.
    pub fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = c;
        }
    }

    /// The raw RGB bytes.
    pub fn bytes(&self) -> Vec<u8> {
        self.pixels.iter().flatten().copied().collect()
    }
}

/// The background colour.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
const BASE: [u8; 3] = [196, 200, 214];
const EDGE: [u8; 3] = [40, 40, 60];

/// A camera direction: the camera sits at azimuth/elevation (degrees) on a
/// sphere around the mesh and looks at its centre; y is up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Rotation about the y axis, degrees (0: looking down −z).
    pub azimuth: f64,
    /// Angle above the xz plane, degrees.
    pub elevation: f64,
}

impl View {
    /// Looking along −z.
    pub const FRONT: View = View {
        azimuth: 0.0,
        elevation: 0.0,
    };
    /// Looking along −x.
    pub const SIDE: View = View {
        azimuth: 90.0,
        elevation: 0.0,
    };
    /// Looking down −y.
    pub const TOP: View = View {
        azimuth: 0.0,
        elevation: 90.0,
    };
    /// The isometric direction (1, 1, 1).
    pub const ISO: View = View {
        azimuth: 45.0,
        elevation: 35.264_389_682_754_654,
    };

    /// (towards the camera, screen right, screen up).
    fn basis(&self) -> (DVec3, DVec3, DVec3) {
        let (az, el) = (self.azimuth.to_radians(), self.elevation.to_radians());
        let c = DVec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
        let up = if c.cross(DVec3::Y).length() > 1e-9 {
            DVec3::Y
        } else {
            -DVec3::Z * el.signum()
        };
        let right = up.cross(c).normalize();
        (c, right, c.cross(right))
    }
}

/// One mesh to draw, with optional decorations.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// The mesh.
    pub mesh: &'a Mesh,
    /// Per-face colours (one per face), or `None` for the default grey.
    pub face_colors: Option<Vec<[u8; 3]>>,
    /// Vertices to mark (drawn as small squares on top).
    pub marked_vertices: Vec<(usize, [u8; 3])>,
    /// Edges to highlight, as vertex pairs.
    pub highlighted_edges: Vec<([u32; 2], [u8; 3])>,
    /// Title drawn above the mesh.
    pub title: String,
}

impl<'a> Panel<'a> {
    /// A plain panel.
    pub fn new(mesh: &'a Mesh, title: impl Into<String>) -> Self {
        Self {
            mesh,
            face_colors: None,
            marked_vertices: Vec::new(),
            highlighted_edges: Vec::new(),
            title: title.into(),
        }
    }
}

/// Options of [`render`] (defaults: 512 × 512 panels, the iso view, no
/// edges, shared framing).
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct RenderOptions {
    /// Size of one panel in pixels.
    pub panel_width: usize,
    /// Height of one panel in pixels (the title takes the top 24).
    pub panel_height: usize,
    /// Camera direction.
    pub view: View,
    /// Draw every edge.
    pub edges: bool,
    /// One framing for all panels (before/after views line up); otherwise
    /// every panel is framed on its own mesh.
    pub shared_framing: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            panel_width: 512,
            panel_height: 512,
            view: View::ISO,
            edges: false,
            shared_framing: true,
        }
    }
}

/// Screen-space box `(lo, hi)` of the meshes' vertices.
fn screen_box<'m>(
    meshes: impl Iterator<Item = &'m Mesh>,
    right: DVec3,
    up: DVec3,
) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for m in meshes {
        for q in m.positions() {
            let s = [q.dot(right), q.dot(up)];
            for k in 0..2 {
                lo[k] = lo[k].min(s[k]);
                hi[k] = hi[k].max(s[k]);
            }
        }
    }
    (lo, hi)
}

const TITLE_HEIGHT: usize = 24;

/// Renders the panels side by side, with one shared framing or each framed
/// on its own mesh.
///
/// Shapes: `panels` side by side, left to right; the image is `panels.len() × panel_width` wide.
pub fn render(panels: &[Panel], options: &RenderOptions) -> Image {
    let (w, h) = (
        options.panel_width.max(16),
        options.panel_height.max(TITLE_HEIGHT + 16),
    );
    let mut image = Image::new(w * panels.len().max(1), h, BACKGROUND);
    let (c, right, up) = options.view.basis();
    let draw_h = (h - TITLE_HEIGHT) as f64;
    // (scale, centre) fitting a screen-space box into the drawing area.
    let fit = |(lo, hi): ([f64; 2], [f64; 2])| {
        let span = [(hi[0] - lo[0]).max(1e-300), (hi[1] - lo[1]).max(1e-300)];
        let scale = 0.92 * (w as f64 / span[0]).min(draw_h / span[1]);
        (scale, [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0])
    };
    let shared = fit(screen_box(panels.iter().map(|p| p.mesh), right, up));
    for (k, panel) in panels.iter().enumerate() {
        let own = screen_box(std::iter::once(panel.mesh), right, up);
        if !own.0[0].is_finite() {
            continue;
        }
        let (scale, centre) = if options.shared_framing {
            shared
        } else {
            fit(own)
        };
        let x0 = (k * w) as f64;
        let project = |q: DVec3| -> DVec3 {
            DVec3::new(
                x0 + w as f64 / 2.0 + (q.dot(right) - centre[0]) * scale,
                TITLE_HEIGHT as f64 + draw_h / 2.0 - (q.dot(up) - centre[1]) * scale,
                q.dot(c),
            )
        };
        draw_panel(&mut image, panel, options, k * w, w, c, &project);
        let tw = 16 * panel.title.chars().count();
        draw_text(
            &mut image,
            (k * w + w.saturating_sub(tw) / 2) as i64,
            4,
            &panel.title,
            [20, 20, 20],
            2,
        );
    }
    image
}

fn draw_panel(
    image: &mut Image,
    panel: &Panel,
    options: &RenderOptions,
    x_start: usize,
    w: usize,
    towards_camera: DVec3,
    project: &dyn Fn(DVec3) -> DVec3,
) {
    let mesh = panel.mesh;
    let h = image.height;
    let mut depth = vec![f64::NEG_INFINITY; w * h];
    let screen: Vec<DVec3> = mesh.positions().iter().map(|&q| project(q)).collect();
    let normals = meshfilter::mesh::geometry::face_normals(mesh);
    for (f, face) in mesh.faces().enumerate() {
        let shade = 0.25 + 0.75 * normals[f].dot(towards_camera).abs();
        let base = panel
            .face_colors
            .as_ref()
            .and_then(|c| c.get(f))
            .copied()
            .unwrap_or(BASE);
        let color = base.map(|b| (b as f64 * shade).round().clamp(0.0, 255.0) as u8);
        for k in 1..face.len() - 1 {
            let t = [
                screen[face[0] as usize],
                screen[face[k] as usize],
                screen[face[k + 1] as usize],
            ];
            fill_triangle(image, &mut depth, x_start, w, t, color);
        }
    }
    let line = |a: DVec3, b: DVec3, color: [u8; 3], bias: f64, image: &mut Image| {
        let n = ((b.x - a.x).abs().max((b.y - a.y).abs()).ceil() as usize).max(1);
        for s in 0..=n {
            let p = a.lerp(b, s as f64 / n as f64);
            let (x, y) = (p.x.floor() as i64, p.y.floor() as i64);
            if x < x_start as i64 || x >= (x_start + w) as i64 || y < 0 || y >= h as i64 {
                continue;
            }
            let i = y as usize * w + (x as usize - x_start);
            if p.z >= depth[i] - bias {
                image.put(x, y, color);
            }
        }
    };
    let bias = 2e-3 * mesh.bounding_box_diagonal();
    if options.edges {
        for face in mesh.faces() {
            for k in 0..face.len() {
                let (a, b) = (face[k] as usize, face[(k + 1) % face.len()] as usize);
                if a < b || !face.contains(&(b as u32)) {
                    line(screen[a], screen[b], EDGE, bias, image);
                }
            }
        }
    }
    for &([a, b], color) in &panel.highlighted_edges {
        let (a, b) = (screen[a as usize], screen[b as usize]);
        for d in [DVec3::ZERO, DVec3::X, DVec3::Y] {
            line(a + d, b + d, color, bias, image);
        }
    }
    for &(v, color) in &panel.marked_vertices {
        let p = screen[v];
        for dy in -2..=2 {
            for dx in -2..=2 {
                let x = p.x.floor() as i64 + dx;
                if x >= x_start as i64 && x < (x_start + w) as i64 {
                    image.put(x, p.y.floor() as i64 + dy, color);
                }
            }
        }
    }
}

/// Fills a screen-space triangle (x, y in pixels, z = depth, larger is
/// nearer) with a depth test, pixel centres at half-integers.
fn fill_triangle(
    image: &mut Image,
    depth: &mut [f64],
    x_start: usize,
    w: usize,
    t: [DVec3; 3],
    color: [u8; 3],
) {
    let h = image.height;
    let area = (t[1].x - t[0].x) * (t[2].y - t[0].y) - (t[2].x - t[0].x) * (t[1].y - t[0].y);
    if area == 0.0 || !area.is_finite() {
        return;
    }
    let xmin = t
        .iter()
        .map(|p| p.x)
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(x_start as f64) as usize;
    let xmax = t
        .iter()
        .map(|p| p.x)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil()
        .min((x_start + w) as f64) as usize;
    let ymin = t
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0) as usize;
    let ymax = t
        .iter()
        .map(|p| p.y)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil()
        .min(h as f64) as usize;
    for y in ymin..ymax {
        for x in xmin..xmax {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let edge = |a: DVec3, b: DVec3| (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
            let (w0, w1, w2) = (
                edge(t[1], t[2]) / area,
                edge(t[2], t[0]) / area,
                edge(t[0], t[1]) / area,
            );
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let z = w0 * t[0].z + w1 * t[1].z + w2 * t[2].z;
            let i = y * w + (x - x_start);
            if z > depth[i] {
                depth[i] = z;
                image.pixels[y * image.width + x] = color;
            }
        }
    }
}

/// Draws `text` with the 8×8 bitmap font, each font pixel `scale` pixels.
pub fn draw_text(image: &mut Image, x: i64, y: i64, text: &str, color: [u8; 3], scale: i64) {
    use font8x8::UnicodeFonts;
    for (k, ch) in text.chars().enumerate() {
        let glyph = font8x8::BASIC_FONTS
            .get(ch)
            .or_else(|| font8x8::LATIN_FONTS.get(ch))
            .unwrap_or([0; 8]);
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    for sy in 0..scale {
                        for sx in 0..scale {
                            image.put(
                                x + (k as i64 * 8 + col) * scale + sx,
                                y + row as i64 * scale + sy,
                                color,
                            );
                        }
                    }
                }
            }
        }
    }
}

/// Face colours by normal error against `truth`: the angle between each
/// face's normal and the truth's, through [`error_color`] scaled so that
/// `max_deg` degrees is red. Faces without a normal (degenerate, in either
/// mesh) are grey.
///
/// Shapes: `mesh` and `truth` have the same faces; the result has one
/// colour per face.
pub fn error_colors(mesh: &Mesh, truth: &Mesh, max_deg: f64) -> Vec<[u8; 3]> {
    use meshfilter::mesh::geometry::face_normals;
    let (a, b) = (face_normals(mesh), face_normals(truth));
    a.iter()
        .zip(&b)
        .map(|(p, q)| {
            if p.length_squared() > 0.0 && q.length_squared() > 0.0 {
                error_color(
                    meshfilter::measure::metrics::angle_between(*p, *q).to_degrees() / max_deg,
                )
            } else {
                [128, 128, 128]
            }
        })
        .collect()
}

/// A blue → green → yellow → red colour map of `t` in [0, 1] (clamped).
pub fn error_color(t: f64) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let stops = [
        [40.0, 70.0, 200.0],
        [60.0, 180.0, 110.0],
        [240.0, 220.0, 60.0],
        [215.0, 40.0, 40.0],
    ];
    let s = t * 3.0;
    let i = (s.floor() as usize).min(2);
    let f = s - i as f64;
    let mut c = [0u8; 3];
    for k in 0..3 {
        c[k] = (stops[i][k] * (1.0 - f) + stops[i + 1][k] * f).round() as u8;
    }
    c
}

/// Appends a horizontal colour bar labelled from 0 to `max_label` below the
/// image (a new image, 40 pixels taller).
pub fn with_color_bar(image: &Image, min_label: &str, max_label: &str) -> Image {
    with_color_bar_of(image, min_label, max_label, error_color)
}

/// Blue (−1) through white (0) to red (+1): signed values such as a
/// displacement along the normal (non-finite or beyond ±1 saturates).
pub fn diverging_color(t: f64) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(-1.0, 1.0)
    } else {
        1.0
    };
    let mix = |a: f64, b: f64, w: f64| (a + (b - a) * w).round() as u8;
    if t < 0.0 {
        let w = -t;
        [
            mix(245.0, 40.0, w),
            mix(245.0, 90.0, w),
            mix(245.0, 200.0, w),
        ]
    } else {
        [
            mix(245.0, 205.0, t),
            mix(245.0, 40.0, t),
            mix(245.0, 40.0, t),
        ]
    }
}

/// The images one above the other (the widest sets the width).
pub fn stack(images: &[Image]) -> Image {
    let width = images.iter().map(|i| i.width).max().unwrap_or(0);
    let height = images.iter().map(|i| i.height).sum();
    let mut out = Image::new(width, height, BACKGROUND);
    let mut y0 = 0;
    for img in images {
        for y in 0..img.height {
            let row = &img.pixels[y * img.width..(y + 1) * img.width];
            out.pixels[(y0 + y) * width..(y0 + y) * width + img.width].copy_from_slice(row);
        }
        y0 += img.height;
    }
    out
}

/// [`with_color_bar`] with another colour map (`color` of 0..1 along the
/// bar, left to right).
pub fn with_color_bar_of(
    image: &Image,
    min_label: &str,
    max_label: &str,
    color: impl Fn(f64) -> [u8; 3],
) -> Image {
    let mut out = Image::new(image.width, image.height + 40, BACKGROUND);
    out.pixels[..image.pixels.len()].copy_from_slice(&image.pixels);
    let (x0, x1) = (image.width / 8, image.width * 7 / 8);
    let y0 = image.height + 6;
    for x in x0..x1 {
        let c = color((x - x0) as f64 / (x1 - x0).max(1) as f64);
        for y in y0..y0 + 14 {
            out.put(x as i64, y as i64, c);
        }
    }
    let y = (y0 + 18) as i64;
    draw_text(&mut out, x0 as i64, y, min_label, [20, 20, 20], 1);
    let lw = 8 * max_label.chars().count();
    draw_text(
        &mut out,
        x1.saturating_sub(lw) as i64,
        y,
        max_label,
        [20, 20, 20],
        1,
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use meshfilter::shapes;

    fn coverage(img: &Image, x0: usize, x1: usize) -> (f64, [usize; 4]) {
        let (mut n, mut bbox) = (0, [usize::MAX, usize::MAX, 0, 0]);
        for y in TITLE_HEIGHT..img.height {
            for x in x0..x1 {
                if img.pixels[y * img.width + x] != BACKGROUND {
                    n += 1;
                    bbox = [
                        bbox[0].min(x),
                        bbox[1].min(y),
                        bbox[2].max(x),
                        bbox[3].max(y),
                    ];
                }
            }
        }
        (
            n as f64 / ((x1 - x0) * (img.height - TITLE_HEIGHT)) as f64,
            bbox,
        )
    }

    #[test]
    fn sphere_fills_the_frame_and_panels_line_up() {
        let m = shapes::icosphere(3);
        let o = RenderOptions {
            panel_width: 200,
            panel_height: 200,
            ..Default::default()
        };
        let img = render(&[Panel::new(&m, "a"), Panel::new(&m, "b")], &o);
        assert_eq!((img.width, img.height), (400, 200));
        let (c0, b0) = coverage(&img, 0, 200);
        let (c1, b1) = coverage(&img, 200, 400);
        // A disc of diameter 0.92 × 176 px: about 0.92² π/4 × 176/200 of the panel.
        assert!(c0 > 0.4 && c0 < 0.7, "{c0}");
        assert_eq!(c0, c1);
        assert_eq!([b0[0] + 200, b0[1], b0[2] + 200, b0[3]], b1);
        // Deterministic.
        assert_eq!(img, render(&[Panel::new(&m, "a"), Panel::new(&m, "b")], &o));
    }

    #[test]
    fn views_and_colours() {
        let m = shapes::cube();
        for v in [
            View::FRONT,
            View::SIDE,
            View::TOP,
            View::ISO,
            View {
                azimuth: 10.0,
                elevation: -90.0,
            },
        ] {
            let o = RenderOptions {
                panel_width: 64,
                panel_height: 96,
                view: v,
                edges: true,
                shared_framing: true,
            };
            let img = render(&[Panel::new(&m, "")], &o);
            assert!(coverage(&img, 0, 64).0 > 0.2, "{v:?}");
        }
        assert_eq!(error_color(0.0), [40, 70, 200]);
        assert_eq!(error_color(1.0), [215, 40, 40]);
        assert_eq!(error_color(f64::NAN), [215, 40, 40]);
    }
}
