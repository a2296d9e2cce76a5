//! The torque atlas as a heat map: a diverging colour map centred at 0 N with a colour bar
//! (ticks on both of its scales), the margin-0 contour (the stable region's edge), the best
//! sampled command and (when given) the synthesis' best command marked, their values in a
//! legend below the plot, axes in N m.

use super::{esc, rich, ticks, titled_header, Edge};
use crate::math::Real;
use crate::synthesis::Atlas;
use std::fmt::Write;

/// Labels of an atlas picture.
#[derive(Clone, Debug, PartialEq)]
pub struct AtlasLabels {
    /// The title.
    pub title: String,
    /// A subtitle.
    pub subtitle: String,
    /// Names of the two slice coordinates (`"tau_1"`, `"tau_2"`).
    pub axes: [String; 2],
}

/// The two halves of the diverging map: negative margins saturate at `-neg`, positive ones at
/// `pos` (each half spans its own range, so a small stable region still shows).
#[derive(Clone, Copy)]
struct Scale {
    neg: Real,
    pos: Real,
}

/// Blue (negative) - white (0) - red (positive).
fn colour(m: Real, sc: Scale) -> (u8, u8, u8) {
    let t = if m < 0.0 {
        (m / sc.neg).max(-1.0)
    } else {
        (m / sc.pos).min(1.0)
    };
    let mix = |a: Real, b: Real, w: Real| (a + (b - a) * w).round() as u8;
    if t < 0.0 {
        let w = -t;
        (mix(247.0, 33.0, w), mix(247.0, 102.0, w), mix(247.0, 172.0, w))
    } else {
        (mix(247.0, 178.0, t), mix(247.0, 24.0, t), mix(247.0, 43.0, t))
    }
}

/// The synthesis' best command, to mark on an atlas beside the best sampled one
/// ([`atlas_svg_with_optimum`]).
#[derive(Clone, Debug, PartialEq)]
pub struct AtlasOptimum {
    /// Its two slice coordinates (N m).
    pub at: [Real; 2],
    /// Its worst margin (N).
    pub margin: Real,
    /// What it is, for the legend (`"proven optimum within 9.2e-4 N"`).
    pub note: String,
}

/// Renders `a` as a standalone SVG document.
#[must_use]
pub fn atlas_svg(a: &Atlas, labels: &AtlasLabels) -> String {
    atlas_svg_with_optimum(a, labels, None)
}

/// [`atlas_svg`] with the synthesis' best command marked too (a diamond; the best sampled
/// command is the triangle), both in the legend below the plot.
#[must_use]
pub fn atlas_svg_with_optimum(a: &Atlas, labels: &AtlasLabels, optimum: Option<&AtlasOptimum>) -> String {
    let (nx, ny) = (a.tau1.len().max(1), a.tau2.len().max(1));
    let (left, top, w, h) = (80.0, 70.0, 440.0, 360.0);
    let (x0, x1) = (a.tau1[0], a.tau1[nx - 1]);
    let (y0, y1) = (a.tau2[0], a.tau2[ny - 1]);
    let px = |x: Real| left + (x - x0) / (x1 - x0).max(1e-12) * w;
    let py = |y: Real| top + h - (y - y0) / (y1 - y0).max(1e-12) * h;
    let (cw, ch) = (w / (nx - 1).max(1) as Real, h / (ny - 1).max(1) as Real);
    let values = || a.margin.iter().flatten().flatten();
    let scale = Scale {
        neg: values().fold(0.0, |s: Real, m| s.max(-m)).max(1e-9),
        pos: values().fold(0.0, |s: Real, m| s.max(*m)).max(1e-9),
    };
    let (width, height) = (left + w + 130.0, top + h + 130.0);
    let mut s = String::new();
    titled_header(&mut s, width, height, &labels.title, &labels.subtitle);
    let _ = writeln!(
        s,
        r##"<defs><clipPath id="plot"><rect x="{left}" y="{top}" width="{w}" height="{h}"/></clipPath></defs>"##
    );
    s.push_str("<g clip-path=\"url(#plot)\">\n");
    cells(&mut s, a, scale, (cw, ch), &px, &py);
    contour(&mut s, a, &px, &py);
    s.push_str("</g>\n");
    frame(&mut s, a, labels, (left, top, w, h), &px, &py);
    let best = best_marker(&mut s, a, &px, &py);
    let optimum = optimum.map(|o| {
        let (x, y) = (px(o.at[0]), py(o.at[1]));
        diamond(&mut s, x, y);
        format!(
            "synthesis: {:.3} N at ({:.2}, {:.3}) N m, {}",
            o.margin,
            o.at[0],
            o.at[1],
            esc(&o.note)
        )
    });
    colour_bar(&mut s, scale, (left + w + 30.0, top, h));
    let mut row = top + h + 52.0;
    let mut legend_row = |s: &mut String, mark: &dyn Fn(&mut String, Real, Real), text: &str| {
        mark(s, left + 8.0, row + 5.0);
        let _ = writeln!(
            s,
            r##"<text x="{tx:.1}" y="{ty:.1}" font-size="11">{text}</text>"##,
            tx = left + 22.0,
            ty = row + 9.0
        );
        row += 18.0;
    };
    if let Some(b) = best {
        legend_row(&mut s, &|s, x, y| triangle(s, x, y), &b);
    }
    if let Some(o) = optimum {
        legend_row(&mut s, &|s, x, y| diamond(s, x, y), &o);
    }
    legend_row(
        &mut s,
        &|s, x, y| {
            let _ = writeln!(
                s,
                r##"<rect x="{a:.1}" y="{b:.1}" width="16" height="10" fill="#bdbdbd"/>"##,
                a = x - 8.0,
                b = y - 5.0
            );
        },
        "no candidate pipe evaluable (a sample outside U_G or without equilibrium)",
    );
    s.push_str("</svg>\n");
    s
}

/// One rectangle per grid point, centred on it (clipped to the frame by the caller), `(cw, ch)`
/// the cell pitch; grey where no candidate is evaluable.
fn cells(
    s: &mut String,
    a: &Atlas,
    scale: Scale,
    (cw, ch): (Real, Real),
    px: &dyn Fn(Real) -> Real,
    py: &dyn Fn(Real) -> Real,
) {
    for (j, row) in a.margin.iter().enumerate() {
        for (i, m) in row.iter().enumerate() {
            let fill = match m {
                Some(m) => {
                    let (r, g, b) = colour(*m, scale);
                    format!("rgb({r},{g},{b})")
                }
                None => "#bdbdbd".into(),
            };
            let _ = writeln!(
                s,
                r##"<rect x="{x:.2}" y="{y:.2}" width="{cw:.2}" height="{ch:.2}" fill="{fill}"/>"##,
                x = px(a.tau1[i]) - cw / 2.0,
                y = py(a.tau2[j]) - ch / 2.0,
                cw = cw + 0.3,
                ch = ch + 0.3
            );
        }
    }
}

/// The best sampled cell's marker; its legend text. The slice coordinates: the first finger's
/// command when shared, else the first two.
fn best_marker(
    s: &mut String,
    a: &Atlas,
    px: &dyn Fn(Real) -> Real,
    py: &dyn Fn(Real) -> Real,
) -> Option<String> {
    let b = a.best.as_ref()?;
    let t = b
        .torques
        .joints()
        .map_or_else(|| b.torques.flat(), |t| t[0].clone());
    if t.len() < 2 {
        return None;
    }
    triangle(s, px(t[0]), py(t[1]));
    Some(format!(
        "best sampled command: {:.3} N at ({:.2}, {:.2}) N m",
        b.margin, t[0], t[1]
    ))
}

/// A black triangle (the best sampled command) centred at `(x, y)`.
fn triangle(s: &mut String, x: Real, y: Real) {
    let _ = writeln!(
        s,
        r##"<path d="M{x:.1},{a:.1} L{b:.1},{c:.1} L{d:.1},{c:.1} z" fill="black" stroke="white" stroke-width="1"/>"##,
        a = y - 7.0,
        b = x - 6.0,
        c = y + 5.0,
        d = x + 6.0
    );
}

/// A white diamond outlined in black (the synthesis' command) centred at `(x, y)`.
fn diamond(s: &mut String, x: Real, y: Real) {
    let _ = writeln!(
        s,
        r##"<path d="M{x:.1},{a:.1} L{b:.1},{y:.1} L{x:.1},{c:.1} L{d:.1},{y:.1} z" fill="white" stroke="black" stroke-width="1.6"/>"##,
        a = y - 7.0,
        b = x + 7.0,
        c = y + 7.0,
        d = x - 7.0
    );
}

/// The margin-0 contour by marching squares over the grid (cells with a missing corner skipped).
fn contour(s: &mut String, a: &Atlas, px: &dyn Fn(Real) -> Real, py: &dyn Fn(Real) -> Real) {
    let at = |i: usize, j: usize| a.margin[j][i];
    let mut d = String::new();
    for j in 0..a.tau2.len().saturating_sub(1) {
        for i in 0..a.tau1.len().saturating_sub(1) {
            let (Some(v00), Some(v10), Some(v01), Some(v11)) =
                (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1))
            else {
                continue;
            };
            // Crossings on the four edges, linearly interpolated.
            let (xa, xb, ya, yb) = (a.tau1[i], a.tau1[i + 1], a.tau2[j], a.tau2[j + 1]);
            let cross = |p: Real, q: Real| (p > 0.0) != (q > 0.0);
            let lerp = |p: Real, q: Real| p / (p - q);
            let mut pts = Vec::new();
            if cross(v00, v10) {
                pts.push((xa + (xb - xa) * lerp(v00, v10), ya));
            }
            if cross(v10, v11) {
                pts.push((xb, ya + (yb - ya) * lerp(v10, v11)));
            }
            if cross(v01, v11) {
                pts.push((xa + (xb - xa) * lerp(v01, v11), yb));
            }
            if cross(v00, v01) {
                pts.push((xa, ya + (yb - ya) * lerp(v00, v01)));
            }
            for pair in pts.chunks_exact(2) {
                let _ = write!(
                    d,
                    "M{:.2},{:.2} L{:.2},{:.2} ",
                    px(pair[0].0),
                    py(pair[0].1),
                    px(pair[1].0),
                    py(pair[1].1)
                );
            }
        }
    }
    if !d.is_empty() {
        let _ = writeln!(
            s,
            r##"<path d="{d}" fill="none" stroke="black" stroke-width="1.6"/>"##
        );
    }
}

fn frame(
    s: &mut String,
    a: &Atlas,
    labels: &AtlasLabels,
    (left, top, w, h): (Real, Real, Real, Real),
    px: &dyn Fn(Real) -> Real,
    py: &dyn Fn(Real) -> Real,
) {
    let _ = writeln!(
        s,
        r##"<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="none" stroke="#555"/>"##
    );
    let label = |t: Real| format!("{t:.2}");
    let range = |v: &[Real]| (v[0], v[v.len() - 1]);
    ticks(s, range(&a.tau1), Edge::Bottom(top + h), px, &label, 10.0);
    ticks(s, range(&a.tau2), Edge::Left(left), py, &label, 10.0);
    let _ = writeln!(
        s,
        r##"<text x="{x:.1}" y="{y:.1}" font-size="12" text-anchor="middle">{n} [N m]</text>"##,
        x = left + w / 2.0,
        y = top + h + 36.0,
        n = rich(&labels.axes[0])
    );
    let _ = writeln!(
        s,
        r##"<text x="{x:.1}" y="{y:.1}" font-size="12" text-anchor="middle" transform="rotate(-90 {x:.1} {y:.1})">{n} [N m]</text>"##,
        x = left - 48.0,
        y = top + h / 2.0,
        n = rich(&labels.axes[1])
    );
}

fn colour_bar(s: &mut String, sc: Scale, (x, top, h): (Real, Real, Real)) {
    // The upper half spans [0, pos], the lower [-neg, 0]; 0 sits in the middle.
    let n = 40;
    for k in 0..n {
        let f = (k as Real + 0.5) / n as Real;
        let m = if f < 0.5 {
            sc.pos * (1.0 - 2.0 * f)
        } else {
            -sc.neg * (2.0 * f - 1.0)
        };
        let (r, g, b) = colour(m, sc);
        let _ = writeln!(
            s,
            r##"<rect x="{x:.1}" y="{y:.2}" width="16" height="{hh:.2}" fill="rgb({r},{g},{b})"/>"##,
            y = top + h * k as Real / n as Real,
            hh = h / n as Real + 0.3
        );
    }
    let _ = writeln!(
        s,
        r##"<rect x="{x:.1}" y="{top}" width="16" height="{h}" fill="none" stroke="#555"/>"##
    );
    // Ticks on each half's own scale (nice steps, about four per half), then the two ends.
    for (span, sign) in [(sc.pos, 1.0), (sc.neg, -1.0)] {
        if span <= 1e-9 {
            continue;
        }
        let step = super::tick_step_for(span, 4.0);
        let mut k = 1;
        while (k as Real) * step < span * 0.85 {
            let v = k as Real * step;
            // Upper half: +pos at the top (0) to 0 at the middle; lower: 0 to -neg at the bottom.
            let frac = if sign > 0.0 {
                0.5 - 0.5 * v / span
            } else {
                0.5 + 0.5 * v / span
            };
            let y = top + h * frac;
            let _ = writeln!(
                s,
                r##"<line x1="{a:.1}" y1="{y:.1}" x2="{b:.1}" y2="{y:.1}" stroke="#555"/><text x="{tx:.1}" y="{ty:.1}" font-size="9" fill="#444">{v:+.2}</text>"##,
                a = x + 16.0,
                b = x + 19.0,
                tx = x + 20.0,
                ty = y + 3.0,
                v = sign * v
            );
            k += 1;
        }
    }
    for (frac, v) in [(0.0, sc.pos), (0.5, 0.0), (1.0, -sc.neg)] {
        let y = top + h * frac;
        // A half without values says so instead of showing its placeholder range.
        let text = if frac != 0.5 && v.abs() <= 1e-9 {
            "none".to_string()
        } else {
            format!("{v:+.2} N")
        };
        let _ = writeln!(
            s,
            r##"<text x="{tx:.1}" y="{ty:.1}" font-size="10">{text}</text>"##,
            tx = x + 20.0,
            ty = y + 3.5
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{tx:.1}" y="{ty:.1}" font-size="10" transform="rotate(-90 {tx:.1} {ty:.1})" text-anchor="middle">worst margin [N]</text>"##,
        tx = x + 78.0,
        ty = top + h / 2.0
    );
}
