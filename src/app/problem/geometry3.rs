//! The 3D forms of a problem file's `[geometry]` (a box, an extruded polygon, a closed surface
//! file: OFF, STL or TetGen .poly) and 3D background sizes.

use super::RawGeometry;
use crate::geometry::Domain3;
use crate::size::SizeField;
use crate::{Error, Result};
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBox {
    min: [f64; 3],
    max: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawExtrude {
    outer: Vec<[f64; 2]>,
    markers: Option<Vec<i32>>,
    holes: Option<Vec<Vec<[f64; 2]>>>,
    hole_markers: Option<Vec<Vec<i32>>>,
    height: f64,
    bottom_marker: Option<i32>,
    top_marker: Option<i32>,
}

/// The 3D domain of `[geometry]`: a box, an extruded polygon or a closed surface file (OFF,
/// STL or TetGen .poly), relative to the problem's folder.
pub(super) fn domain_3d(g: RawGeometry, base: &Path) -> Result<Domain3> {
    if g.outer.is_some() || g.markers.is_some() || g.holes.is_some() || g.hole_markers.is_some() {
        return Err(Error::input(
            "geometry.outer, markers, holes and hole_markers are 2D forms; dimension is 3 (a prism is geometry.extrude)",
        ));
    }
    match (g.bbox, g.extrude, g.file) {
        (Some(b), None, None) => Domain3::cuboid(b.min, b.max),
        (None, Some(e), None) => Domain3::extrude(
            e.outer,
            e.markers,
            e.holes.unwrap_or_default(),
            e.hole_markers,
            e.height,
            e.bottom_marker,
            e.top_marker,
        ),
        (None, None, Some(f)) => {
            let p = base.join(&f);
            let shown = p.display().to_string();
            let ext = p
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or("")
                .to_ascii_lowercase();
            let d = match ext.as_str() {
                "off" => {
                    let s = crate::io::read_off(&p)?;
                    let facets = s
                        .faces
                        .into_iter()
                        .zip(s.face_markers)
                        .map(|(f, m)| (vec![f.into_iter().map(|v| v as u32).collect()], m))
                        .collect();
                    Domain3::from_facets(s.vertices, facets)
                }
                "stl" => {
                    let s = crate::io::read_stl(&p)?;
                    let tris: Vec<[u32; 3]> = s
                        .faces
                        .iter()
                        .map(|f| [f[0] as u32, f[1] as u32, f[2] as u32])
                        .collect();
                    Domain3::from_triangles(s.vertices, &tris)
                }
                "poly" => {
                    let s = crate::io::read_poly3(&p)?;
                    if !s.holes.is_empty() {
                        return Err(Error::input(format!(
                            "{shown}: {} volume holes: cavities are not supported (one closed surface is expected)",
                            s.holes.len()
                        )));
                    }
                    let facets = s
                        .facets
                        .into_iter()
                        .map(|f| {
                            let polys = f
                                .polygons
                                .into_iter()
                                .map(|l| l.into_iter().map(|v| v as u32).collect())
                                .collect();
                            (polys, f.holes, f.marker)
                        })
                        .collect();
                    Domain3::from_poly_facets(s.vertices, facets)
                }
                _ => {
                    return Err(Error::input(format!(
                    "geometry.file = \"{f}\": 3D domains are read from .off, .stl or .poly files"
                )))
                }
            };
            d.map_err(|e| e.context(shown))
        }
        (None, None, None) => Err(Error::input(
            "geometry: missing box, extrude or file (dimension is 3)",
        )),
        _ => Err(Error::input(
            "geometry: give only one of box, extrude and file",
        )),
    }
}

/// A 3D background size field from a tetrahedral mesh file with a nodal `size` array.
pub fn read_background3(path: &Path, shown: &str) -> Result<SizeField> {
    let (bg, origin) = super::nodal_sizes::<3>(path, shown)?;
    Ok(SizeField::background3(bg, origin))
}
