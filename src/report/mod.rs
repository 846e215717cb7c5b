//! Pictures for people: meshes coloured by an element scalar (q, the element error), the
//! distribution of element errors over the adaptive steps, and the convergence of eta against
//! the degrees of freedom, and the tau and q histograms with and without relaxation (Fig. 8).
//! Every function returns a self-contained SVG document as a string.

mod histograms;
mod mesh_svg;
mod plots;

pub use histograms::svg_relax_histograms;
pub use mesh_svg::{
    oblique_view, scalar_picture, svg_mesh_quality, svg_mesh_scalar, svg_mesh_with, MeshPicture,
    DEFAULT_EYE,
};
pub use plots::{svg_convergence, svg_error_distribution};

use std::fmt::Write;

/// Viridis, sampled at nine points: readable in grey and by colour-blind readers.
const VIRIDIS: [[u8; 3]; 9] = [
    [0x44, 0x01, 0x54],
    [0x47, 0x2d, 0x7b],
    [0x3b, 0x52, 0x8b],
    [0x2c, 0x72, 0x8e],
    [0x21, 0x91, 0x8c],
    [0x28, 0xae, 0x80],
    [0x5e, 0xc9, 0x62],
    [0xad, 0xdc, 0x30],
    [0xfd, 0xe7, 0x25],
];

/// The colour of `t` in [0, 1] on the viridis scale.
pub(crate) fn colormap(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|k| (a[k] as f64 + f * (b[k] as f64 - a[k] as f64)).round() as u8)
}

pub(crate) fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Distinct line colours for the series of a plot (Tableau 10).
const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// Text safe inside SVG elements and attributes.
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A coordinate rounded to 0.1 px, without a trailing ".0": keeps big pictures small.
pub(crate) fn px(out: &mut String, x: f64) {
    let r = (x * 10.0).round() as i64;
    if r % 10 == 0 {
        let _ = write!(out, "{}", r / 10);
    } else {
        let _ = write!(
            out,
            "{}{}.{}",
            if r < 0 { "-" } else { "" },
            (r / 10).abs(),
            (r % 10).abs()
        );
    }
}

/// A short label for a tick value.
pub(crate) fn tick_label(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

pub(crate) fn svg_open(w: f64, h: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" \
         viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"13\">"
    );
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    s
}
