//! SVG rendering of force-flow diagrams.
//!
//! Each flow cell shows one arrow: the sum of the unit vectors of the tested in-plane axes
//! whose Theorem 1 verdict is determined, each signed the way the object is guaranteed to slide
//! (so x "+" and y "-" give an arrow toward +x -y; an undetermined axis adds nothing), drawn
//! at a fixed length; a circle where no in-plane axis is determined; a cross where there is no equilibrium (Phi empty); a small dot
//! where `p_G` is outside U_G. Axes are in metres, with ticks, labels, a legend and a title.

use crate::diagram::{CellState, Diagram, Grid};
use crate::math::Real;
use crate::sliding::Sense;
use std::fmt::Write;

/// Labels of a rendered diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct Labels {
    /// The title (first line).
    pub title: String,
    /// A subtitle (parameters).
    pub subtitle: String,
    /// Name of the horizontal (first in-plane) axis, e.g. `"x"`.
    pub u_name: String,
    /// Name of the vertical (second in-plane) axis.
    pub v_name: String,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn tick_step(span: Real) -> Real {
    let raw = span / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}

/// Renders `d` as a standalone SVG document.
#[must_use]
pub fn svg(d: &Diagram, labels: &Labels) -> String {
    let g = &d.grid;
    let (u0, u1) = g.u_range;
    let (v0, v1) = g.v_range;
    let plot_w = 520.0;
    let scale = plot_w / (u1 - u0).abs().max(1e-12);
    let plot_h = (v1 - v0).abs() * scale;
    let (left, top) = (80.0, 70.0);
    let legend_h = 70.0;
    let (width, height) = (left + plot_w + 30.0, top + plot_h + 60.0 + legend_h);
    let px = |u: Real| left + (u - u0) * scale;
    let py = |v: Real| top + (v1 - v) * scale;
    let cell = scale * (u1 - u0).abs() / (g.n.max(2) - 1) as Real;
    let arrow = 0.45 * cell;
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="Helvetica, Arial, sans-serif">
<defs><marker id="head" viewBox="0 0 10 10" refX="8" refY="5" markerWidth="5" markerHeight="5" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#1f4e9c"/></marker></defs>
<rect width="100%" height="100%" fill="white"/>
<text x="{cx:.1}" y="28" font-size="17" text-anchor="middle">{title}</text>
<text x="{cx:.1}" y="50" font-size="12" text-anchor="middle" fill="#444">{sub}</text>
<rect x="{left}" y="{top}" width="{plot_w:.1}" height="{plot_h:.1}" fill="none" stroke="#888"/>
"##,
        cx = width / 2.0,
        title = esc(&labels.title),
        sub = esc(&labels.subtitle),
    );
    // Ticks and labels.
    for (lo, hi, horizontal) in [(u0, u1, true), (v0, v1, false)] {
        let step = tick_step(hi - lo);
        let mut t = (lo / step).ceil() * step;
        while t <= hi + 1e-9 * step {
            let lab = format!("{:.2}", if t.abs() < 1e-12 { 0.0 } else { t });
            if horizontal {
                let x = px(t);
                let _ = writeln!(
                    s,
                    r##"<line x1="{x:.1}" y1="{b:.1}" x2="{x:.1}" y2="{b2:.1}" stroke="#444"/><text x="{x:.1}" y="{ty:.1}" font-size="11" text-anchor="middle">{lab}</text>"##,
                    b = top + plot_h,
                    b2 = top + plot_h + 5.0,
                    ty = top + plot_h + 19.0
                );
            } else {
                let y = py(t);
                let _ = writeln!(
                    s,
                    r##"<line x1="{l2:.1}" y1="{y:.1}" x2="{left:.1}" y2="{y:.1}" stroke="#444"/><text x="{tx:.1}" y="{ty:.1}" font-size="11" text-anchor="end">{lab}</text>"##,
                    l2 = left - 5.0,
                    tx = left - 8.0,
                    ty = y + 4.0
                );
            }
            t += step;
        }
    }
    let _ = writeln!(
        s,
        r##"<text x="{x:.1}" y="{y:.1}" font-size="13" text-anchor="middle">{u} [m]</text>"##,
        x = left + plot_w / 2.0,
        y = top + plot_h + 38.0,
        u = esc(&labels.u_name)
    );
    let _ = writeln!(
        s,
        r##"<text x="{x:.1}" y="{y:.1}" font-size="13" text-anchor="middle" transform="rotate(-90 {x:.1} {y:.1})">{v} [m]</text>"##,
        x = left - 50.0,
        y = top + plot_h / 2.0,
        v = esc(&labels.v_name)
    );
    // Cells.
    let (u_axis, v_axis) = (g.plane.u.into_inner(), g.plane.v.into_inner());
    for c in &d.cells {
        let (x, y) = (
            px(Grid::coord(g.u_range, c.i, g.n)),
            py(Grid::coord(g.v_range, c.j, g.n)),
        );
        match &c.state {
            CellState::Flow { axes, .. } => {
                let (mut su, mut sv) = (0.0, 0.0);
                for a in axes {
                    let Some(sense) = a.verdict.slides else { continue };
                    let Some(f) = d.axes.iter().find(|f| f.name == a.name) else {
                        continue;
                    };
                    let sg = if sense == Sense::Positive { 1.0 } else { -1.0 };
                    su += sg * f.dir.dot(&u_axis);
                    sv += sg * f.dir.dot(&v_axis);
                }
                let len = su.hypot(sv);
                if len > 1e-9 {
                    let (ex, ey) = (x + su / len * arrow, y - sv / len * arrow);
                    let (bx, by) = (x - su / len * arrow * 0.5, y + sv / len * arrow * 0.5);
                    let _ = writeln!(
                        s,
                        r##"<line x1="{bx:.1}" y1="{by:.1}" x2="{ex:.1}" y2="{ey:.1}" stroke="#1f4e9c" stroke-width="1.2" marker-end="url(#head)"/>"##
                    );
                } else {
                    let _ = writeln!(
                        s,
                        r##"<circle cx="{x:.1}" cy="{y:.1}" r="{r:.1}" fill="none" stroke="#2a2a2a" stroke-width="1"/>"##,
                        r = 0.22 * cell
                    );
                }
            }
            CellState::NoEquilibrium { .. }
            | CellState::Unbounded { .. }
            | CellState::SolverTrouble { .. } => {
                let k = 0.18 * cell;
                let _ = writeln!(
                    s,
                    r##"<path d="M{a:.1},{b:.1} L{c:.1},{e:.1} M{a:.1},{e:.1} L{c:.1},{b:.1}" stroke="#c0392b" stroke-width="1"/>"##,
                    a = x - k,
                    b = y - k,
                    c = x + k,
                    e = y + k
                );
            }
            CellState::Outside { .. } => {
                let _ = writeln!(
                    s,
                    r##"<circle cx="{x:.1}" cy="{y:.1}" r="{r:.1}" fill="#bbbbbb"/>"##,
                    r = (0.08 * cell).max(0.8)
                );
            }
        }
    }
    // Legend.
    let ly = top + plot_h + 62.0;
    let items = [
        ("arrow", "guaranteed sliding, Theorem 1 (i)"),
        ("circle", "undetermined, Theorem 1 (ii)"),
        ("cross", "no equilibrium (Phi empty)"),
        ("dot", "outside U_G (no enveloping posture)"),
    ];
    for (k, (kind, text)) in items.iter().enumerate() {
        let x = left + (k % 2) as Real * 270.0;
        let y = ly + (k / 2) as Real * 22.0;
        match *kind {
            "arrow" => {
                let _ = write!(
                    s,
                    r##"<line x1="{x:.1}" y1="{y:.1}" x2="{x2:.1}" y2="{y:.1}" stroke="#1f4e9c" stroke-width="1.3" marker-end="url(#head)"/>"##,
                    x2 = x + 16.0
                );
            }
            "circle" => {
                let _ = write!(
                    s,
                    r##"<circle cx="{cx:.1}" cy="{y:.1}" r="4" fill="none" stroke="#2a2a2a"/>"##,
                    cx = x + 8.0
                );
            }
            "cross" => {
                let _ = write!(
                    s,
                    r##"<path d="M{a:.1},{b:.1} L{c:.1},{e:.1} M{a:.1},{e:.1} L{c:.1},{b:.1}" stroke="#c0392b"/>"##,
                    a = x + 4.0,
                    b = y - 4.0,
                    c = x + 12.0,
                    e = y + 4.0
                );
            }
            _ => {
                let _ = write!(
                    s,
                    r##"<circle cx="{cx:.1}" cy="{y:.1}" r="2" fill="#bbbbbb"/>"##,
                    cx = x + 8.0
                );
            }
        }
        let _ = writeln!(
            s,
            r##"<text x="{tx:.1}" y="{ty:.1}" font-size="12">{t}</text>"##,
            tx = x + 24.0,
            ty = y + 4.0,
            t = esc(text)
        );
    }
    s.push_str("</svg>\n");
    s
}
