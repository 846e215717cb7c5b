//! Line plots of the adaptive loop: the distribution of log element errors per step (one
//! frequency curve each, so that the narrowing the paper shows in Figs. 11 and 15 reads at a
//! glance) and eta against the degrees of freedom on log-log axes with a reference slope.

use std::fmt::Write;

use super::{esc, svg_open, tick_label, PALETTE};

const W: f64 = 720.0;
const H: f64 = 460.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 180.0;
const TOP: f64 = 44.0;
const BOTTOM: f64 = 56.0;
const BINS: usize = 30;

/// A plot frame: data ranges (log10 when the axis is logarithmic) and the mapping to pixels.
struct Axes {
    x: (f64, f64),
    y: (f64, f64),
    xlog: bool,
    ylog: bool,
}

impl Axes {
    fn sx(&self, v: f64) -> f64 {
        let v = if self.xlog { v.log10() } else { v };
        LEFT + (v - self.x.0) / (self.x.1 - self.x.0) * (W - LEFT - RIGHT)
    }

    fn sy(&self, v: f64) -> f64 {
        let v = if self.ylog { v.log10() } else { v };
        H - BOTTOM - (v - self.y.0) / (self.y.1 - self.y.0) * (H - TOP - BOTTOM)
    }

    /// Frame, ticks, grid and labels.
    fn draw(&self, s: &mut String, title: &str, xlabel: &str, ylabel: &str) {
        let (x0, x1, y0, y1) = (LEFT, W - RIGHT, TOP, H - BOTTOM);
        let _ = writeln!(
            s,
            "<text x=\"{LEFT}\" y=\"26\" font-size=\"16\">{}</text>",
            esc(title)
        );
        for (v, label) in ticks(self.x, self.xlog) {
            let px = self.sx(v);
            let _ = writeln!(
                s,
                "<line x1=\"{px:.1}\" y1=\"{y0}\" x2=\"{px:.1}\" y2=\"{y1}\" stroke=\"#e4e4e4\"/>\
                 <text x=\"{px:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"11\">{label}</text>",
                y1 + 16.0
            );
        }
        for (v, label) in ticks(self.y, self.ylog) {
            let py = self.sy(v);
            let _ = writeln!(
                s,
                "<line x1=\"{x0}\" y1=\"{py:.1}\" x2=\"{x1}\" y2=\"{py:.1}\" stroke=\"#e4e4e4\"/>\
                 <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" font-size=\"11\">{label}</text>",
                x0 - 6.0,
                py + 4.0
            );
        }
        let _ = writeln!(
            s,
            "<rect x=\"{x0}\" y=\"{y0}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#333\"/>",
            x1 - x0,
            y1 - y0
        );
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            (x0 + x1) / 2.0,
            H - 14.0,
            esc(xlabel)
        );
        let _ = writeln!(
            s,
            "<text transform=\"translate(18 {:.1}) rotate(-90)\" text-anchor=\"middle\">{}</text>",
            (y0 + y1) / 2.0,
            esc(ylabel)
        );
    }
}

/// Tick positions (data units) and labels: decades on a log axis, 1-2-5 steps otherwise.
fn ticks(range: (f64, f64), log: bool) -> Vec<(f64, String)> {
    let (a, b) = range;
    if log {
        // Decades; with fewer than two in view, 2 and 5 times them as well.
        let mults: &[f64] = if b - a < 2.5 {
            &[1.0, 2.0, 5.0]
        } else {
            &[1.0]
        };
        let step = ((b - a) / 8.0).floor() as usize + 1;
        let mut out = Vec::new();
        for k in (a.floor() as i32..=b.ceil() as i32).step_by(step) {
            for m in mults {
                let v = m * 10f64.powi(k);
                if (a..=b).contains(&v.log10()) {
                    let label = if (-3..=4).contains(&k) {
                        tick_label(v)
                    } else {
                        format!("{m}e{k}")
                    };
                    out.push((v, label));
                }
            }
        }
        return out;
    }
    let raw = (b - a) / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut out = Vec::new();
    let mut v = (a / step).ceil() * step;
    while v <= b + 1e-9 * step {
        out.push((v, tick_label(if v.abs() < 1e-12 * step { 0.0 } else { v })));
        v += step;
    }
    out
}

fn legend(s: &mut String, k: usize, colour: &str, text: &str) {
    let (x, y) = (W - RIGHT + 16.0, TOP + 14.0 + 20.0 * k as f64);
    let _ = writeln!(
        s,
        "<line x1=\"{x}\" y1=\"{y}\" x2=\"{:.1}\" y2=\"{y}\" stroke=\"{colour}\" stroke-width=\"2.5\"/>\
         <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\">{}</text>",
        x + 22.0,
        x + 28.0,
        y + 4.0,
        esc(text)
    );
}

/// Pads a data range so that curves do not touch the frame; a point range becomes an interval.
fn pad(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let d = if hi > lo { (hi - lo) * frac } else { 0.5 };
    (lo - d, hi + d)
}

/// The distribution of element errors of several steps on one plot: for each step (name,
/// element errors), the percentage of elements per bin of log10(error). Zero and negative
/// errors are left out.
pub fn svg_error_distribution(steps: &[(String, Vec<f64>)]) -> String {
    let logs: Vec<Vec<f64>> = steps
        .iter()
        .map(|(_, v)| {
            v.iter()
                .filter(|x| x.is_finite() && **x > 0.0)
                .map(|x| x.log10())
                .collect()
        })
        .collect();
    let (lo, hi) = logs
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = pad(lo, hi, 0.02);
    let width = (hi - lo) / BINS as f64;
    let hists: Vec<Vec<f64>> = logs
        .iter()
        .map(|l| {
            let mut h = vec![0.0; BINS];
            for &v in l {
                h[(((v - lo) / width) as usize).min(BINS - 1)] += 1.0;
            }
            let n = l.len().max(1) as f64;
            h.iter().map(|c| 100.0 * c / n).collect()
        })
        .collect();
    let ymax = hists
        .iter()
        .flatten()
        .copied()
        .fold(0.0f64, f64::max)
        .max(1.0);
    let axes = Axes {
        x: (lo, hi),
        y: (0.0, ymax * 1.08),
        xlog: false,
        ylog: false,
    };
    let mut s = svg_open(W, H);
    axes.draw(
        &mut s,
        "Distribution of element errors",
        "log10(element error)",
        "% of elements",
    );
    for (k, h) in hists.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let mut pts = String::new();
        for (b, &c) in h.iter().enumerate() {
            let x = lo + (b as f64 + 0.5) * width;
            let _ = write!(pts, "{:.1},{:.1} ", axes.sx(x), axes.sy(c));
        }
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\" stroke-linejoin=\"round\"/>",
            pts.trim_end()
        );
        legend(
            &mut s,
            k,
            colour,
            &format!("{} ({} el.)", steps[k].0, steps[k].1.len()),
        );
    }
    s.push_str("</svg>\n");
    s
}

/// A slope as a short fraction when it is one (-1/2, -1/3, -2/3, ...).
fn slope_label(m: f64) -> String {
    for d in 1..=6 {
        let n = m * d as f64;
        if (n - n.round()).abs() < 1e-9 {
            let n = n.round() as i64;
            return if d == 1 {
                format!("{n}")
            } else {
                format!("{n}/{d}")
            };
        }
    }
    format!("{m:.3}")
}

/// eta against degrees of freedom on log-log axes, one line per series (name, (dofs, eta)
/// points); with `reference_slope` (e.g. -0.5, the optimal rate of linear elements in 2D), a
/// dashed line of that slope through the first point of the first series, labelled.
pub fn svg_convergence(
    series: &[(String, Vec<(f64, f64)>)],
    reference_slope: Option<f64>,
) -> String {
    let pts = || {
        series
            .iter()
            .flat_map(|(_, p)| p.iter())
            .filter(|(x, y)| *x > 0.0 && *y > 0.0)
    };
    let fold = |f: fn(&(f64, f64)) -> f64| {
        pts()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            })
    };
    let (x0, x1) = fold(|p| p.0.log10());
    let (y0, y1) = fold(|p| p.1.log10());
    let axes = Axes {
        x: pad(x0, x1, 0.06),
        y: pad(y0, y1, 0.08),
        xlog: true,
        ylog: true,
    };
    let mut s = svg_open(W, H);
    axes.draw(
        &mut s,
        "Convergence of the estimated error",
        "degrees of freedom",
        "eta",
    );
    let _ = writeln!(
        s,
        "<clipPath id=\"frame\"><rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{:.1}\" height=\"{:.1}\"/></clipPath>",
        W - LEFT - RIGHT,
        H - TOP - BOTTOM
    );
    let mut k_legend = 0;
    if let (Some(m), Some(&first)) = (
        reference_slope,
        series
            .first()
            .and_then(|(_, p)| p.iter().find(|(x, y)| *x > 0.0 && *y > 0.0)),
    ) {
        reference_line(&mut s, &axes, m, first);
        k_legend = 1;
    }
    for (k, (name, p)) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        draw_series(&mut s, &axes, colour, p);
        legend(&mut s, k + k_legend, colour, name);
    }
    s.push_str("</svg>\n");
    s
}

/// The dashed line of slope `m` through `(px0, py0)` across the frame, labelled beside it and
/// in the legend's first row.
fn reference_line(s: &mut String, axes: &Axes, m: f64, (px0, py0): (f64, f64)) {
    let (xa, xb) = (10f64.powf(axes.x.0), 10f64.powf(axes.x.1));
    let y = |x: f64| py0 * (x / px0).powf(m);
    let _ = writeln!(
        s,
        "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#555\" stroke-dasharray=\"6 4\" clip-path=\"url(#frame)\"/>",
        axes.sx(xa),
        axes.sy(y(xa)),
        axes.sx(xb),
        axes.sy(y(xb))
    );
    // The label sits above the line, two thirds along, clear of the first points.
    let xl = 10f64.powf(axes.x.0 + 0.7 * (axes.x.1 - axes.x.0));
    let (lx, ly) = (axes.sx(xl), axes.sy(y(xl)) - 10.0);
    let ly = ly.clamp(TOP + 14.0, H - BOTTOM - 6.0);
    let _ = writeln!(
        s,
        "<text x=\"{lx:.1}\" y=\"{ly:.1}\" text-anchor=\"start\" fill=\"#555\" font-size=\"12\">slope {}</text>",
        slope_label(m)
    );
    let _ = writeln!(
        s,
        "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2:.1}\" y2=\"{1}\" stroke=\"#555\" stroke-dasharray=\"6 4\"/>\
         <text x=\"{3:.1}\" y=\"{4:.1}\" font-size=\"12\">slope {5}</text>",
        W - RIGHT + 16.0,
        TOP + 14.0,
        W - RIGHT + 38.0,
        W - RIGHT + 44.0,
        TOP + 18.0,
        slope_label(m)
    );
}

/// One series' positive points as a polyline with a dot at each.
fn draw_series(s: &mut String, axes: &Axes, colour: &str, p: &[(f64, f64)]) {
    let p: Vec<&(f64, f64)> = p.iter().filter(|(x, y)| *x > 0.0 && *y > 0.0).collect();
    let mut line = String::new();
    for (x, y) in &p {
        let _ = write!(line, "{:.1},{:.1} ", axes.sx(*x), axes.sy(*y));
    }
    let _ = writeln!(
        s,
        "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\"/>",
        line.trim_end()
    );
    for (x, y) in &p {
        let _ = writeln!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3.5\" fill=\"{colour}\"/>",
            axes.sx(*x),
            axes.sy(*y)
        );
    }
}
