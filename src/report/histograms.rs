//! The paper's Fig. 8: the distributions of the element shape measures tau and q of a mesh made
//! with relaxation against one made without it (plain Delaunay of the initial bubbles), as two
//! panels of side-by-side bars, in 2D (triangles) or 3D (tetrahedra).

use std::fmt::Write;

use super::{esc, svg_open, tick_label, PALETTE};
use crate::mesh::quality::element_qualities;
use crate::mesh::Mesh;

const BINS: usize = 20;
const PANEL_W: f64 = 400.0;
const PANEL_H: f64 = 300.0;
const LEFT: f64 = 60.0;
const GAP: f64 = 70.0;
const TOP: f64 = 70.0;
const BOTTOM: f64 = 56.0;

/// Percent of `values` in each of `BINS` equal bins of [0, 1] (1 itself in the last).
fn percent_bins(values: &[f64]) -> [f64; BINS] {
    let mut h = [0.0; BINS];
    for &v in values {
        if v.is_finite() {
            h[((v.max(0.0) * BINS as f64) as usize).min(BINS - 1)] += 1.0;
        }
    }
    let n = values.len().max(1) as f64;
    h.map(|c| 100.0 * c / n)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// One panel at horizontal offset `x0`: bars of each series per bin, axes and labels.
fn panel(s: &mut String, x0: f64, measure: &str, series: &[(&str, Vec<f64>)]) {
    let hists: Vec<[f64; BINS]> = series.iter().map(|(_, v)| percent_bins(v)).collect();
    let top = hists.iter().flatten().copied().fold(1.0f64, f64::max) * 1.1;
    let (y0, y1) = (TOP, TOP + PANEL_H);
    let sy = |p: f64| y1 - p / top * PANEL_H;
    let bin_w = PANEL_W / BINS as f64;
    let bar_w = bin_w / (series.len() as f64 + 0.5);
    let raw = top / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|st| *st >= raw)
        .unwrap_or(10.0 * mag);
    let mut t = 0.0;
    while t <= top {
        let _ = writeln!(
            s,
            "<line x1=\"{x0}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#e4e4e4\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" font-size=\"11\">{}</text>",
            sy(t),
            x0 + PANEL_W,
            sy(t),
            x0 - 6.0,
            sy(t) + 4.0,
            tick_label(t)
        );
        t += step;
    }
    for (k, h) in hists.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        for (b, &p) in h.iter().enumerate() {
            if p <= 0.0 {
                continue;
            }
            let x = x0 + b as f64 * bin_w + 0.25 * bar_w + k as f64 * bar_w;
            let _ = writeln!(
                s,
                "<rect x=\"{x:.1}\" y=\"{:.1}\" width=\"{bar_w:.1}\" height=\"{:.1}\" fill=\"{colour}\"/>",
                sy(p),
                y1 - sy(p)
            );
        }
    }
    for i in 0..=5 {
        let v = i as f64 / 5.0;
        let x = x0 + v * PANEL_W;
        let _ = writeln!(
            s,
            "<text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"11\">{}</text>",
            y1 + 16.0,
            tick_label(v)
        );
    }
    let _ = writeln!(
        s,
        "<rect x=\"{x0}\" y=\"{y0}\" width=\"{PANEL_W}\" height=\"{PANEL_H}\" fill=\"none\" stroke=\"#333\"/>\
         <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
        x0 + PANEL_W / 2.0,
        y1 + 38.0,
        esc(measure)
    );
    for (k, (name, v)) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let y = y0 + 16.0 + 18.0 * k as f64;
        let _ = writeln!(
            s,
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"12\" height=\"10\" fill=\"{colour}\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\">{} (mean {:.3})</text>",
            x0 + 10.0,
            y - 9.0,
            x0 + 28.0,
            y,
            esc(name),
            mean(v)
        );
    }
}

/// The tau and q histograms of `relaxed` (bubble packing with relaxation) against `plain`
/// (`--no-relax`), each bar the percent of that mesh's elements in a bin of width 0.05.
pub fn svg_relax_histograms<const D: usize>(relaxed: &Mesh<D>, plain: &Mesh<D>) -> String {
    let measures = |m: &Mesh<D>| {
        let e = element_qualities(m);
        let tau: Vec<f64> = e.iter().map(|x| x.tau).collect();
        let q: Vec<f64> = e.iter().map(|x| x.q).collect();
        (tau, q)
    };
    let (rt, rq) = measures(relaxed);
    let (pt, pq) = measures(plain);
    let what = if D == 2 { "triangles" } else { "tetrahedra" };
    let names = [
        format!("relaxed, {} {what}", relaxed.n_elements()),
        format!("no relaxation, {} {what}", plain.n_elements()),
    ];
    let w = LEFT + 2.0 * PANEL_W + GAP + 20.0;
    let mut s = svg_open(w, TOP + PANEL_H + BOTTOM);
    let _ = writeln!(
        s,
        "<text x=\"{LEFT}\" y=\"28\" font-size=\"16\">Element quality with and without relaxation \
         (% of {what} per bin)</text>"
    );
    panel(
        &mut s,
        LEFT,
        "tau (edge-length ratio)",
        &[(&names[0], rt), (&names[1], pt)],
    );
    panel(
        &mut s,
        LEFT + PANEL_W + GAP,
        "q (radius ratio)",
        &[(&names[0], rq), (&names[1], pq)],
    );
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_count_every_value_once() {
        let h = percent_bins(&[0.0, 0.5, 0.97, 1.0]);
        assert_eq!(h[0], 25.0);
        assert_eq!(h[10], 25.0);
        assert_eq!(h[BINS - 1], 50.0);
        assert!((h.iter().sum::<f64>() - 100.0).abs() < 1e-12);
    }
}
