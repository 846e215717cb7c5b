//! The paper's examples, embedded in the binary: `bubblemesh demo NAME`.

/// (name, what it is, the problem file).
pub const DEMOS: &[(&str, &str, &str)] = &[
    (
        "square2d",
        "4.1: square block, plane strain, traction on the left side, bottom fixed",
        include_str!("square2d.toml"),
    ),
    (
        "lshape2d",
        "4.2: L-shape 80 x 80, plane stress, traction on the left, rollers on the arm ends",
        include_str!("lshape2d.toml"),
    ),
    (
        "cube3d",
        "4.3: cube 40 x 40 x 40, traction on the left side, bottom fixed; one refinement",
        include_str!("cube3d.toml"),
    ),
    (
        "lshape3d",
        "4.4: the L-shape of 4.2 extruded by 40, its loads and supports, bottom on rollers",
        include_str!("lshape3d.toml"),
    ),
];

/// The problem file of demo `name`.
pub fn demo(name: &str) -> Option<&'static str> {
    DEMOS.iter().find(|d| d.0 == name).map(|d| d.2)
}
