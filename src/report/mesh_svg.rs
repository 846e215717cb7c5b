//! A mesh drawn as SVG, each element filled by a scalar on the viridis scale with a colour bar:
//! the 2D triangles, or the boundary surface of a 3D mesh from a fixed oblique view (back faces
//! culled, the rest painted far to near). Shared by `io`'s `.svg` writer and the adaptive report.

use std::collections::HashMap;
use std::fmt::Write;

use super::{colormap, esc, hex, px, svg_open, tick_label};
use crate::mesh::quality::element_qs;
use crate::mesh::Mesh;

/// Colour levels of a picture: elements of one level share one `<path>` in 2D.
const LEVELS: usize = 64;
/// Width of the drawing area, px.
const PLOT: f64 = 680.0;
/// Elements whose mean edge on screen is above this (px) get dark outlines.
const OUTLINE_PX: f64 = 5.0;

/// How to draw a scalar on a mesh.
#[derive(Clone, Debug, Default)]
pub struct MeshPicture {
    /// The line above the picture.
    pub title: String,
    /// The line below it (counts, statistics).
    pub caption: String,
    /// The name of the scalar, beside the colour bar.
    pub label: String,
    /// The values mapped to the two ends of the colour bar; the data's range when `None`.
    pub range: Option<(f64, f64)>,
    /// A logarithmic colour scale (non-positive values are drawn grey).
    pub log_scale: bool,
    /// 3D: the direction towards the eye (z up on the screen where it can be); the default
    /// oblique view [`DEFAULT_EYE`] when `None`. See [`oblique_view`].
    pub eye: Option<[f64; 3]>,
}

/// The default view of a 3D boundary: from -x, -y and above.
pub const DEFAULT_EYE: [f64; 3] = [-1.0, -1.7, 1.2];

/// The mesh with each element coloured by `values` (one per element), with a colour bar;
/// `log_scale` for quantities that span decades such as the element error.
pub fn svg_mesh_scalar<const D: usize>(
    mesh: &Mesh<D>,
    values: &[f64],
    title: &str,
    log_scale: bool,
) -> String {
    svg_mesh_with(
        mesh,
        values,
        &scalar_picture(mesh, values, title, log_scale),
    )
}

/// The picture settings of [`svg_mesh_scalar`]: the title, a caption with the counts and the
/// values' range, the data's range on the colour bar, the default view.
pub fn scalar_picture<const D: usize>(
    mesh: &Mesh<D>,
    values: &[f64],
    title: &str,
    log_scale: bool,
) -> MeshPicture {
    let finite: Vec<f64> = values
        .iter()
        .copied()
        .filter(|v| v.is_finite() && (!log_scale || *v > 0.0))
        .collect();
    let (lo, hi) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let caption = format!(
        "nodes {}, elements {}, min {}, max {}",
        mesh.nodes.len(),
        mesh.n_elements(),
        tick_label(lo),
        tick_label(hi)
    );
    MeshPicture {
        title: title.to_string(),
        caption,
        label: String::new(),
        range: None,
        log_scale,
        eye: None,
    }
}

/// Of the four oblique views from above (the default one and its mirror images through the
/// planes x = 0 and y = 0), the one whose visible boundary faces show the most of `values`
/// (each face's element value times its area on the screen): where the error of a 3D mesh
/// is. Views from below are left out: with z up on the screen, a box seen from below reads as
/// its inside corner. `None` in 2D. Ties go to the earlier view, the default first.
pub fn oblique_view<const D: usize>(mesh: &Mesh<D>, values: &[f64]) -> Option<[f64; 3]> {
    if D != 3 {
        return None;
    }
    let m3 = as_mesh3(mesh);
    // each face's normal scaled by twice its area, and its element
    let faces: Vec<([f64; 3], usize)> = boundary_faces(&m3)
        .into_iter()
        .map(|(f, t)| {
            let v = f.map(|i| m3.nodes[i as usize]);
            (cross(sub(v[1], v[0]), sub(v[2], v[0])), t)
        })
        .collect();
    let mut best: Option<([f64; 3], f64)> = None;
    for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
        let eye = [sx * DEFAULT_EYE[0], sy * DEFAULT_EYE[1], DEFAULT_EYE[2]];
        let e = normalize(eye);
        let shown: f64 = faces
            .iter()
            .map(|(n, t)| {
                let v = values
                    .get(*t)
                    .copied()
                    .filter(|v| v.is_finite())
                    .unwrap_or(0.0);
                v * dot(*n, e).max(0.0)
            })
            .sum();
        if best.is_none_or(|(_, b)| shown > b) {
            best = Some((eye, shown));
        }
    }
    best.map(|(e, _)| e)
}

/// The 3D mesh of a `Mesh<D>` known to be 3D (elements alone).
fn as_mesh3<const D: usize>(mesh: &Mesh<D>) -> Mesh<3> {
    Mesh::<3> {
        nodes: mesh.nodes.iter().map(|p| [p[0], p[1], p[2]]).collect(),
        elements: mesh.elements.clone(),
        ..Mesh::default()
    }
}

/// The mesh shaded by element quality q, captioned with nodes, elements, mean q and min q.
pub fn svg_mesh_quality<const D: usize>(mesh: &Mesh<D>) -> String {
    let q = element_qs(mesh);
    let n = q.len().max(1) as f64;
    let mean = q.iter().sum::<f64>() / n;
    let min = q.iter().copied().fold(f64::INFINITY, f64::min);
    // A fixed top and a rounded bottom keep pictures of different meshes comparable.
    let bottom = if min.is_finite() {
        (min * 10.0).floor() / 10.0
    } else {
        0.0
    };
    let pic = MeshPicture {
        title: if D == 2 {
            "Triangles shaded by element quality q".into()
        } else {
            "Boundary of the tetrahedral mesh, each face shaded by q of its tetrahedron".into()
        },
        caption: format!(
            "nodes {}, elements {}, mean q {:.4}, min q {:.4}",
            mesh.nodes.len(),
            mesh.n_elements(),
            if q.is_empty() { f64::NAN } else { mean },
            min
        ),
        label: "q".into(),
        range: Some((bottom.min(0.9), 1.0)),
        log_scale: false,
        eye: None,
    };
    svg_mesh_with(mesh, &q, &pic)
}

/// A flat triangle on screen with its colour level (None: no valid value) and shade.
struct Face {
    pts: [[f64; 2]; 3],
    level: Option<usize>,
    depth: f64,
    shade: f64,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalize(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    a.map(|x| x / l)
}

/// The faces of the tetrahedra that no other tetrahedron shares, each with its tetrahedron and
/// its vertices ordered so that the normal points out of the mesh.
fn boundary_faces(mesh: &Mesh<3>) -> Vec<([u32; 3], usize)> {
    let mut seen: HashMap<[u32; 3], (usize, [u32; 3], u32)> = HashMap::new();
    for (t, el) in mesh.elements().enumerate() {
        for k in 0..4 {
            let f = [el[(k + 1) % 4], el[(k + 2) % 4], el[(k + 3) % 4]];
            let mut key = f;
            key.sort_unstable();
            if seen.remove(&key).is_none() {
                seen.insert(key, (t, f, el[k]));
            }
        }
    }
    let p = |v: u32| mesh.nodes[v as usize];
    let mut out: Vec<([u32; 3], usize)> = seen
        .into_values()
        .map(|(t, f, opp)| {
            let n = cross(sub(p(f[1]), p(f[0])), sub(p(f[2]), p(f[0])));
            let f = if dot(n, sub(p(opp), p(f[0]))) > 0.0 {
                [f[0], f[2], f[1]]
            } else {
                f
            };
            (f, t)
        })
        .collect();
    // The hash map's order is arbitrary: sort for the same bytes on every run.
    out.sort_unstable();
    out
}

/// Left and top margins of the drawing area, px.
const MARGIN: f64 = 20.0;
const TOP: f64 = 44.0;

/// Draws the mesh with `values` (one per element) as described by `pic`.
pub fn svg_mesh_with<const D: usize>(mesh: &Mesh<D>, values: &[f64], pic: &MeshPicture) -> String {
    let scale = Scale::new(values, pic);
    let faces = if D == 2 {
        plane_faces(mesh, values, &scale)
    } else {
        front_faces(mesh, values, &scale, pic.eye.unwrap_or(DEFAULT_EYE))
    };
    let frame = Frame::fit(&faces);
    let outline = outlined(&faces, frame.scale);

    let mut s = svg_open(frame.width, frame.height);
    let _ = writeln!(
        s,
        "<text x=\"{MARGIN}\" y=\"26\" font-size=\"16\">{}</text>",
        esc(&pic.title)
    );
    if D == 2 {
        draw_by_level(&mut s, &faces, &frame, outline);
    } else {
        draw_far_to_near(&mut s, &faces, &frame, outline);
    }
    let _ = writeln!(s, "</g>");
    colour_bar(&mut s, &frame, &scale, pic);
    let _ = writeln!(
        s,
        "<text x=\"{MARGIN}\" y=\"{:.1}\">{}</text>",
        frame.height - 14.0,
        esc(&pic.caption)
    );
    s.push_str("</svg>\n");
    s
}

/// The colour scale: the range of the values (their log10 on a log scale) mapped to the levels.
struct Scale {
    lo: f64,
    hi: f64,
    log_scale: bool,
}

impl Scale {
    /// The range of `pic`, or else that of the valid values, widened when it is a single value.
    fn new(values: &[f64], pic: &MeshPicture) -> Scale {
        let tf = |v: f64| on_scale(v, pic.log_scale);
        let (lo, hi) = match pic.range {
            Some((a, b)) => (tf(a).unwrap_or(0.0), tf(b).unwrap_or(1.0)),
            None => values
                .iter()
                .filter_map(|&v| tf(v))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                }),
        };
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo - 0.5, lo + 0.5)
        } else {
            (0.0, 1.0)
        };
        Scale {
            lo,
            hi,
            log_scale: pic.log_scale,
        }
    }

    /// The colour level of element `e`, None when it has no valid value.
    fn level(&self, values: &[f64], e: usize) -> Option<usize> {
        let v = on_scale(*values.get(e)?, self.log_scale)?;
        let t = ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0);
        Some(((t * LEVELS as f64) as usize).min(LEVELS - 1))
    }
}

/// Where `v` sits on the scale (its log10 on a log scale), None when it cannot be drawn.
fn on_scale(v: f64, log_scale: bool) -> Option<f64> {
    if !v.is_finite() || (log_scale && v <= 0.0) {
        None
    } else if log_scale {
        Some(v.log10())
    } else {
        Some(v)
    }
}

/// The triangles of a 2D mesh in world units, y pointing down as on the screen.
fn plane_faces<const D: usize>(mesh: &Mesh<D>, values: &[f64], scale: &Scale) -> Vec<Face> {
    let mut faces: Vec<Face> = Vec::new();
    for (e, el) in mesh.elements().enumerate() {
        let pts = [0, 1, 2].map(|k| {
            let p = &mesh.nodes[el[k] as usize];
            [p[0], -p[1]]
        });
        faces.push(Face {
            pts,
            level: scale.level(values, e),
            depth: 0.0,
            shade: 1.0,
        });
    }
    faces
}

/// The boundary faces of a 3D mesh that face the eye, projected to the view plane, lit, and
/// sorted far to near.
fn front_faces<const D: usize>(
    mesh: &Mesh<D>,
    values: &[f64],
    scale: &Scale,
    eye: [f64; 3],
) -> Vec<Face> {
    let m3 = as_mesh3(mesh);
    let eye = normalize(eye);
    // z up on the screen, unless the eye looks along z
    let up_hint = if eye[2].abs() > 0.99 {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let right = normalize(cross(up_hint, eye));
    let up = cross(eye, right);
    // the light comes from the eye's side of each axis, as in the default view
    let light = normalize(std::array::from_fn(|k| {
        [0.6, 1.2, 1.8][k] * if eye[k] < 0.0 { -1.0 } else { 1.0 }
    }));
    let mut faces: Vec<Face> = Vec::new();
    for (f, t) in boundary_faces(&m3) {
        let v = f.map(|i| m3.nodes[i as usize]);
        let n = normalize(cross(sub(v[1], v[0]), sub(v[2], v[0])));
        if dot(n, eye) <= 0.0 {
            continue; // a back face: hidden by the front of a closed surface
        }
        let pts = v.map(|p| [dot(p, right), -dot(p, up)]);
        let depth = v.iter().map(|&p| dot(p, eye)).sum::<f64>() / 3.0;
        faces.push(Face {
            pts,
            level: scale.level(values, t),
            depth,
            shade: 0.55 + 0.45 * dot(n, light).abs(),
        });
    }
    faces.sort_by(|a, b| a.depth.total_cmp(&b.depth));
    faces
}

/// The fit of the faces' box to the drawing area, and the picture's size.
struct Frame {
    x0: f64,
    y0: f64,
    /// px per world unit.
    scale: f64,
    /// The drawing's width and height, px.
    pw: f64,
    ph: f64,
    width: f64,
    height: f64,
}

impl Frame {
    /// The frame that fits `faces` (a unit box when there are none).
    fn fit(faces: &[Face]) -> Frame {
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for f in faces {
            for p in f.pts {
                x0 = x0.min(p[0]);
                x1 = x1.max(p[0]);
                y0 = y0.min(p[1]);
                y1 = y1.max(p[1]);
            }
        }
        if !x0.is_finite() {
            (x0, y0, x1, y1) = (0.0, 0.0, 1.0, 1.0);
        }
        let scale = PLOT / (x1 - x0).max(y1 - y0).max(f64::MIN_POSITIVE);
        let (pw, ph) = ((x1 - x0) * scale, (y1 - y0) * scale);
        Frame {
            x0,
            y0,
            scale,
            pw,
            ph,
            width: MARGIN + pw.max(200.0) + 110.0,
            height: TOP + ph.max(220.0) + 40.0,
        }
    }

    /// A world point on the screen.
    fn screen(&self, p: [f64; 2]) -> [f64; 2] {
        [
            MARGIN + (p[0] - self.x0) * self.scale,
            TOP + (p[1] - self.y0) * self.scale,
        ]
    }
}

/// True when the elements are large enough on screen for dark outlines.
fn outlined(faces: &[Face], scale: f64) -> bool {
    let area: f64 = faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.pts;
            0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs()
        })
        .sum::<f64>()
        * scale
        * scale;
    // Mean edge of an equilateral triangle with the mean area.
    let mean_edge = (4.0 * area / faces.len().max(1) as f64 / 3f64.sqrt()).sqrt();
    mean_edge > OUTLINE_PX
}

/// The fill of a face: its level's colour, shaded, or grey without a valid value.
fn colour(f: &Face) -> String {
    match f.level {
        Some(l) => {
            let c = colormap((l as f64 + 0.5) / LEVELS as f64);
            hex(c.map(|x| (x as f64 * f.shade).round() as u8))
        }
        None => "#bbbbbb".into(),
    }
}

/// Appends the closed outline of a face to a path's data.
fn push_face(path: &mut String, f: &Face, frame: &Frame) {
    for (k, p) in f.pts.iter().enumerate() {
        let q = frame.screen(*p);
        path.push(if k == 0 { 'M' } else { 'L' });
        px(path, q[0]);
        path.push(' ');
        px(path, q[1]);
    }
    path.push('Z');
}

/// The 2D faces, one path per colour level, in an open `<g>`.
fn draw_by_level(s: &mut String, faces: &[Face], frame: &Frame, outline: bool) {
    // One path per colour level; a thin stroke of the fill colour hides the seams that
    // anti-aliasing leaves between small neighbours.
    let mut by_level: Vec<Vec<usize>> = vec![Vec::new(); LEVELS + 1];
    for (i, f) in faces.iter().enumerate() {
        by_level[f.level.unwrap_or(LEVELS)].push(i);
    }
    if outline {
        let _ = writeln!(
            s,
            "<g stroke=\"#333\" stroke-width=\"0.5\" stroke-linejoin=\"round\">"
        );
    } else {
        let _ = writeln!(s, "<g stroke-width=\"0.3\" stroke-linejoin=\"round\">");
    }
    let mut path = String::new();
    for members in by_level.iter().filter(|m| !m.is_empty()) {
        path.clear();
        for &i in members {
            push_face(&mut path, &faces[i], frame);
        }
        let c = colour(&faces[members[0]]);
        if outline {
            let _ = writeln!(s, "<path fill=\"{c}\" d=\"{path}\"/>");
        } else {
            let _ = writeln!(s, "<path fill=\"{c}\" stroke=\"{c}\" d=\"{path}\"/>");
        }
    }
}

/// The 3D faces, one path each in the given (far to near) order, in an open `<g>`.
fn draw_far_to_near(s: &mut String, faces: &[Face], frame: &Frame, outline: bool) {
    let stroke = if outline { "#222" } else { "none" };
    let _ = writeln!(
        s,
        "<g stroke=\"{stroke}\" stroke-width=\"0.4\" stroke-linejoin=\"round\">"
    );
    let mut path = String::new();
    for f in faces {
        path.clear();
        push_face(&mut path, f, frame);
        let _ = writeln!(s, "<path fill=\"{}\" d=\"{path}\"/>", colour(f));
    }
}

/// The colour bar right of the drawing, with ticks in the data's own units.
fn colour_bar(s: &mut String, frame: &Frame, scale: &Scale, pic: &MeshPicture) {
    let (lo, hi) = (scale.lo, scale.hi);
    let (bx, by, bw, bh) = (
        MARGIN + frame.pw.max(200.0) + 24.0,
        TOP + 10.0,
        18.0,
        (frame.ph.max(220.0) - 20.0).min(360.0),
    );
    let _ = writeln!(
        s,
        "<defs><linearGradient id=\"bar\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">"
    );
    for k in 0..=8 {
        let t = k as f64 / 8.0;
        let _ = writeln!(
            s,
            "<stop offset=\"{t}\" stop-color=\"{}\"/>",
            hex(colormap(t))
        );
    }
    let _ = writeln!(s, "</linearGradient></defs>");
    let _ = writeln!(
        s,
        "<rect x=\"{bx:.1}\" y=\"{by:.1}\" width=\"{bw}\" height=\"{bh:.1}\" fill=\"url(#bar)\" stroke=\"#333\" stroke-width=\"0.5\"/>"
    );
    if !pic.label.is_empty() {
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            bx + bw / 2.0,
            by - 4.0,
            esc(&pic.label)
        );
    }
    for k in 0..=4 {
        let t = k as f64 / 4.0;
        let v = lo + t * (hi - lo);
        let v = if pic.log_scale { 10f64.powf(v) } else { v };
        let y = by + bh * (1.0 - t);
        let _ = writeln!(
            s,
            "<line x1=\"{:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#333\"/><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\">{}</text>",
            bx + bw,
            bx + bw + 4.0,
            bx + bw + 6.0,
            y + 4.0,
            tick_label(v)
        );
    }
}
