//! Pictures of Phi's shape: a Fig. 4-style 2-D projection (the polygon, the origin, the weight
//! offset `Mg`, the axis extremes) and an orthographic 3-D view of a force projection (shaded
//! facets, the origin, and the admissible external force set `Phi_ext = -Phi` in outline).

use super::{rich, tick_step, ticks, titled_header, Edge};
use crate::math::{DVector, Real, Vector3};
use crate::polytope::Polytope;
use std::fmt::Write;

/// Labels of a projection picture.
#[derive(Clone, Debug, PartialEq)]
pub struct ProjectionLabels {
    /// The title.
    pub title: String,
    /// A subtitle (parameters).
    pub subtitle: String,
    /// Axis names, in the projection's order (`"f_x"`, `"f_z"`, ...).
    pub axes: Vec<String>,
    /// The unit of every axis (`"N"` or `"N m"`).
    pub unit: String,
}

/// A linear map from data to screen: `equal` keeps one scale for both axes (a 3-D view), else
/// each axis fills the plot (a 2-D chart with its own ticks).
struct View2 {
    lo: [Real; 2],
    scale: [Real; 2],
    left: Real,
    top: Real,
    size: [Real; 2],
}

impl View2 {
    fn new(lo: [Real; 2], hi: [Real; 2], width: Real, left: Real, top: Real, equal: bool) -> Self {
        let span = [(hi[0] - lo[0]).max(1e-12), (hi[1] - lo[1]).max(1e-12)];
        let scale = if equal {
            let s = width / span[0].max(span[1]);
            [s, s]
        } else {
            [width / span[0], width / span[1]]
        };
        Self {
            lo,
            scale,
            left,
            top,
            size: [span[0] * scale[0], span[1] * scale[1]],
        }
    }

    fn x(&self, u: Real) -> Real {
        self.left + (u - self.lo[0]) * self.scale[0]
    }

    fn y(&self, v: Real) -> Real {
        self.top + self.size[1] - (v - self.lo[1]) * self.scale[1]
    }
}

/// Ticks and axis names of a 2-D plot.
fn axes2(s: &mut String, v: &View2, lo: [Real; 2], hi: [Real; 2], labels: &ProjectionLabels) {
    let (l, t, w, h) = (v.left, v.top, v.size[0], v.size[1]);
    let _ = writeln!(
        s,
        r##"<rect x="{l:.1}" y="{t:.1}" width="{w:.1}" height="{h:.1}" fill="none" stroke="#888"/>"##
    );
    let label = |x: Real| {
        let lab = format!("{x}");
        if lab.len() > 7 {
            format!("{x:.3}")
        } else {
            lab
        }
    };
    let round = |x: Real, k: usize| {
        let step = tick_step(hi[k] - lo[k]);
        (x / step).round() * step
    };
    ticks(
        s,
        (lo[0], hi[0]),
        Edge::Bottom(t + h),
        &|x| v.x(x),
        &|x| label(round(x, 0)),
        10.0,
    );
    ticks(
        s,
        (lo[1], hi[1]),
        Edge::Left(l),
        &|y| v.y(y),
        &|y| label(round(y, 1)),
        10.0,
    );
    let name = |k: usize| {
        rich(&format!(
            "{} [{}]",
            labels.axes.get(k).map_or("", String::as_str),
            labels.unit
        ))
    };
    let _ = writeln!(
        s,
        r##"<text x="{x:.1}" y="{y:.1}" font-size="12" text-anchor="middle">{n}</text>"##,
        x = l + w / 2.0,
        y = t + h + 36.0,
        n = name(0)
    );
    let _ = writeln!(
        s,
        r##"<text x="{x:.1}" y="{y:.1}" font-size="12" text-anchor="middle" transform="rotate(-90 {x:.1} {y:.1})">{n}</text>"##,
        x = l - 48.0,
        y = t + h / 2.0,
        n = name(1)
    );
}

/// The bounding box of `pts` padded by 12% (and including the origin).
fn bounds2(pts: &[[Real; 2]]) -> ([Real; 2], [Real; 2]) {
    let mut lo: [Real; 2] = [0.0; 2];
    let mut hi: [Real; 2] = [0.0; 2];
    for p in pts {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    for k in 0..2 {
        let pad = 0.12 * (hi[k] - lo[k]).max(1e-9);
        lo[k] -= pad;
        hi[k] += pad;
    }
    (lo, hi)
}

/// A Fig. 4-style picture of a 2-D projection: the polygon, the origin O, the weight offset
/// `mg` (the projection of `[Mg; 0]`), and the axis extremes (dashed lines at the min and max of
/// each coordinate, labelled `f^min`, `f^max`).
///
/// # Panics
/// If the polytope is not 2-D (a programmer error).
#[must_use]
pub fn projection_svg(p: &Polytope, mg: &DVector, labels: &ProjectionLabels) -> String {
    assert_eq!(p.dim(), 2, "a 2-D projection");
    let pts: Vec<[Real; 2]> = p
        .vertices()
        .iter()
        .map(|v| [v[0], v[1]])
        .chain([[mg[0], mg[1]]])
        .collect();
    let (lo, hi) = bounds2(&pts);
    let v = View2::new(lo, hi, 400.0, 80.0, 70.0, false);
    let width = v.left + v.size[0] + 90.0;
    let columns = 2;
    // Unequal scales (the two spans differ) are stated under the legend.
    let ratio = v.scale[1] / v.scale[0];
    let unequal = (ratio - 1.0).abs() > 0.01;
    let height = v.top + v.size[1] + 70.0 + 20.0 * (4 / columns) as Real + if unequal { 20.0 } else { 0.0 };
    let mut s = String::new();
    titled_header(&mut s, width, height, &labels.title, &labels.subtitle);
    axes2(&mut s, &v, lo, hi, labels);
    if unequal {
        let name = |k: usize| labels.axes.get(k).map_or("", String::as_str).to_string();
        let _ = writeln!(
            s,
            r##"<text x="{x:.1}" y="{y:.1}" font-size="11" fill="#444">{t}</text>"##,
            x = v.left,
            y = v.top + v.size[1] + 60.0 + 20.0 * (4 / columns) as Real + 4.0,
            t = rich(&format!(
                "axes not to scale: 1 {u} of {b} is drawn {ratio:.2} times as long as 1 {u} of {a}",
                u = labels.unit,
                a = name(0),
                b = name(1),
            ))
        );
    }
    let poly: Vec<String> = p
        .vertices()
        .iter()
        .map(|q| format!("{:.2},{:.2}", v.x(q[0]), v.y(q[1])))
        .collect();
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="#9ecae1" fill-opacity="0.6" stroke="#1f4e9c" stroke-width="1.5"/>"##,
        poly.join(" ")
    );
    extreme_lines(&mut s, p, &v, labels);
    origin_and_weight(&mut s, &v, mg);
    legend(
        &mut s,
        v.left,
        v.top + v.size[1] + 60.0,
        columns,
        &[
            (
                r##"<rect x="0" y="-7" width="16" height="10" fill="#9ecae1" stroke="#1f4e9c"/>"##,
                "projection of Phi",
            ),
            (r##"<circle cx="8" cy="-2" r="4" fill="black"/>"##, "origin O"),
            (
                r##"<rect x="4" y="-6" width="8" height="8" fill="#e31a1c"/>"##,
                "weight offset Mg",
            ),
            (
                r##"<line x1="0" y1="-2" x2="16" y2="-2" stroke="#b15928" stroke-dasharray="4 3"/>"##,
                "axis extremes f^min, f^max",
            ),
        ],
    );
    s.push_str("</svg>\n");
    s
}

/// The axis extremes of a 2-D projection: dashed lines at the min and max of each
/// coordinate, labelled `f^min`, `f^max`.
fn extreme_lines(s: &mut String, p: &Polytope, v: &View2, labels: &ProjectionLabels) {
    for k in 0..2 {
        let e = DVector::from_fn(2, |i, _| if i == k { 1.0 } else { 0.0 });
        let (min, max) = (-p.support(&-&e), p.support(&e));
        for (val, tag) in [(min, "min"), (max, "max")] {
            let name = labels.axes.get(k).map_or("", String::as_str);
            let name = rich(&format!("{name}^{tag}"));
            if k == 0 {
                let x = v.x(val);
                let _ = writeln!(
                    s,
                    r##"<line x1="{x:.1}" y1="{t:.1}" x2="{x:.1}" y2="{b:.1}" stroke="#b15928" stroke-dasharray="4 3"/><text x="{x:.1}" y="{ty:.1}" font-size="10" fill="#b15928" text-anchor="middle">{name}</text>"##,
                    t = v.top,
                    b = v.top + v.size[1],
                    ty = v.top - 4.0
                );
            } else {
                let y = v.y(val);
                let _ = writeln!(
                    s,
                    r##"<line x1="{l:.1}" y1="{y:.1}" x2="{r:.1}" y2="{y:.1}" stroke="#b15928" stroke-dasharray="4 3"/><text x="{tx:.1}" y="{ty:.1}" font-size="10" fill="#b15928">{name}</text>"##,
                    l = v.left,
                    r = v.left + v.size[0],
                    tx = v.left + v.size[0] + 3.0,
                    ty = y + 3.5
                );
            }
        }
    }
}

/// The origin O and the weight offset `mg` of a 2-D projection.
fn origin_and_weight(s: &mut String, v: &View2, mg: &DVector) {
    let (ox, oy) = (v.x(0.0), v.y(0.0));
    let _ = writeln!(
        s,
        r##"<circle cx="{ox:.1}" cy="{oy:.1}" r="4" fill="black"/><text x="{tx:.1}" y="{ty:.1}" font-size="12">O</text>"##,
        tx = ox + 6.0,
        ty = oy - 6.0
    );
    let (gx, gy) = (v.x(mg[0]), v.y(mg[1]));
    let _ = writeln!(
        s,
        r##"<rect x="{x:.1}" y="{y:.1}" width="8" height="8" fill="#e31a1c"/><text x="{tx:.1}" y="{ty:.1}" font-size="12" fill="#e31a1c">Mg</text>"##,
        x = gx - 4.0,
        y = gy - 4.0,
        tx = gx + 7.0,
        ty = gy + 14.0
    );
}

fn legend(s: &mut String, x0: Real, y0: Real, columns: usize, items: &[(&str, &str)]) {
    for (k, (mark, text)) in items.iter().enumerate() {
        let x = x0 + (k % columns) as Real * 230.0;
        let y = y0 + (k / columns) as Real * 20.0;
        let _ = writeln!(
            s,
            r##"<g transform="translate({x:.1},{y:.1})">{mark}<text x="24" y="2" font-size="11">{t}</text></g>"##,
            t = rich(text)
        );
    }
}

/// An orthographic 3-D view of a 3-D force projection: facets shaded by their normal, drawn
/// back to front, the origin, and `Phi_ext = -Phi` (the admissible external forces) in dashed
/// outline. Axes are drawn from the origin with their names.
///
/// # Panics
/// If the polytope is not 3-D (a programmer error).
#[must_use]
pub fn projection_svg_3d(p: &Polytope, labels: &ProjectionLabels) -> String {
    assert_eq!(p.dim(), 3, "a 3-D projection");
    let ext = p.negated();
    let reach = p.vertices().iter().map(|q| q.norm()).fold(0.0, Real::max);
    let cam = Camera::new(p, &ext, reach);
    let (width, height) = (560.0, cam.v.top + cam.v.size[1] + 110.0);
    let mut s = String::new();
    titled_header(&mut s, width, height, &labels.title, &labels.subtitle);
    // Phi_ext in dashed outline, behind.
    for f in ext.facets() {
        let _ = writeln!(
            s,
            r##"<polygon points="{}" fill="none" stroke="#888" stroke-width="0.8" stroke-dasharray="3 2"/>"##,
            cam.polygon(f, ext.vertices())
        );
    }
    shaded_facets(&mut s, p, &cam);
    axes3(&mut s, &cam, reach, labels);
    legend(
        &mut s,
        cam.v.left,
        cam.v.top + cam.v.size[1] + 40.0,
        1,
        &[
            (
                r##"<rect x="0" y="-7" width="16" height="10" fill="rgb(160,200,230)" stroke="#1f4e9c"/>"##,
                "force projection of Phi",
            ),
            (
                r##"<rect x="0" y="-7" width="16" height="10" fill="none" stroke="#888" stroke-dasharray="3 2"/>"##,
                "admissible external forces Phi_ext = -Phi",
            ),
            (r##"<circle cx="8" cy="-2" r="4" fill="black"/>"##, "origin O"),
        ],
    );
    s.push_str("</svg>\n");
    s
}

/// The orthographic view of the 3-D pictures: azimuth 35 degrees about z, elevation 25
/// degrees, fitted to Phi, `Phi_ext` and the axes out to `reach`.
struct Camera {
    right: Vector3,
    up: Vector3,
    toward: Vector3,
    v: View2,
}

fn v3(q: &DVector) -> Vector3 {
    Vector3::new(q[0], q[1], q[2])
}

impl Camera {
    fn new(p: &Polytope, ext: &Polytope, reach: Real) -> Self {
        let (az, el) = (35f64.to_radians(), 25f64.to_radians());
        let right = Vector3::new(az.cos(), az.sin(), 0.0);
        let up = Vector3::new(-az.sin() * el.sin(), az.cos() * el.sin(), el.cos());
        let toward = right.cross(&up);
        let screen = |q: &Vector3| [q.dot(&right), q.dot(&up)];
        let mut all: Vec<[Real; 2]> = p
            .vertices()
            .iter()
            .chain(ext.vertices())
            .map(|q| screen(&v3(q)))
            .collect();
        for k in 0..3 {
            all.push(screen(&(Vector3::ith(k, 1.0) * reach)));
        }
        let (lo, hi) = bounds2(&all);
        Self {
            right,
            up,
            toward,
            v: View2::new(lo, hi, 440.0, 60.0, 70.0, true),
        }
    }

    /// The screen position of a point.
    fn at(&self, q: &Vector3) -> (Real, Real) {
        (self.v.x(q.dot(&self.right)), self.v.y(q.dot(&self.up)))
    }

    /// A facet's points attribute.
    fn polygon(&self, f: &crate::polytope::Facet, verts: &[DVector]) -> String {
        f.vertices
            .iter()
            .map(|&i| {
                let (x, y) = self.at(&v3(&verts[i]));
                format!("{x:.2},{y:.2}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// Phi's facets, back to front, shaded by the normal against a light from the viewer's side.
fn shaded_facets(s: &mut String, p: &Polytope, cam: &Camera) {
    let light = (cam.toward * 0.8 + cam.up * 0.45 + cam.right * 0.25).normalize();
    let mut order: Vec<(Real, usize)> = p
        .facets()
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let c =
                f.vertices.iter().map(|&j| v3(&p.vertices()[j])).sum::<Vector3>() / f.vertices.len() as Real;
            (c.dot(&cam.toward), i)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, i) in order {
        let f = &p.facets()[i];
        let n = v3(&f.normal);
        let shade = 0.2 + 0.8 * n.dot(&light).max(0.0);
        let (r, g, b) = (
            (40.0 + 190.0 * shade) as u8,
            (80.0 + 160.0 * shade) as u8,
            (140.0 + 110.0 * shade) as u8,
        );
        let _ = writeln!(
            s,
            r##"<polygon points="{}" fill="rgb({r},{g},{b})" stroke="#1f4e9c" stroke-width="0.5"/>"##,
            cam.polygon(f, p.vertices())
        );
    }
}

/// The axes from the origin out to `reach` with their names, and the origin.
fn axes3(s: &mut String, cam: &Camera, reach: Real, labels: &ProjectionLabels) {
    let (ox, oy) = cam.at(&Vector3::zeros());
    for k in 0..3 {
        let (x, y) = cam.at(&(Vector3::ith(k, 1.0) * reach));
        let name = rich(&format!(
            "{} [{}]",
            labels.axes.get(k).map_or("", String::as_str),
            labels.unit
        ));
        let _ = writeln!(
            s,
            r##"<line x1="{ox:.1}" y1="{oy:.1}" x2="{x:.1}" y2="{y:.1}" stroke="#333" stroke-width="1"/><text x="{x:.1}" y="{y:.1}" font-size="11" dx="4" dy="-3">{name}</text>"##
        );
    }
    let _ = writeln!(
        s,
        r##"<circle cx="{ox:.1}" cy="{oy:.1}" r="4" fill="black"/><text x="{tx:.1}" y="{ty:.1}" font-size="12">O</text>"##,
        tx = ox + 6.0,
        ty = oy + 14.0
    );
}
