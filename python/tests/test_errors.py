"""Bad input raises ValueError with the command line's one-line message."""

import bubblemesh
import pytest

from conftest import LSHAPE


def _cli_message(cli, tmp_path, text):
    p = tmp_path / "p.toml"
    p.write_text(text)
    code, _, err = cli("mesh", p, "-o", tmp_path / "m.msh")
    assert code == 2
    assert err.startswith("bubblemesh: ")
    return err[len("bubblemesh: "):]


def test_a_bad_problem_file_says_what_the_cli_says(cli, tmp_path):
    text = "dimension = 2\n[geometry]\nouter = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nhh = 0.1\n"
    msg = _cli_message(cli, tmp_path, text)
    with pytest.raises(ValueError) as e:
        bubblemesh.load_problem(tmp_path / "p.toml")
    assert str(e.value) == msg
    assert "unknown field `hh`" in msg


@pytest.mark.parametrize(
    "toml_geometry, kwargs",
    [
        ("outer = [[0,0],[1,1],[1,0],[0,1]]\n[size]\nh = 0.1", dict(outer=[[0, 0], [1, 1], [1, 0], [0, 1]], h=0.1)),
        ("outer = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nh = 0.0", dict(outer=[[0, 0], [1, 0], [1, 1], [0, 1]], h=0.0)),
        ("outer = [[0,0],[1,0],[1,1],[0,1]]\n[size]\nexpr = \"x +\"", dict(outer=[[0, 0], [1, 0], [1, 1], [0, 1]], size="x +")),
        (
            "outer = [[0,0],[1,0],[1,1],[0,1]]\nholes = [[[2,2],[3,2],[3,3]]]\n[size]\nh = 0.1",
            dict(outer=[[0, 0], [1, 0], [1, 1], [0, 1]], holes=[[[2, 2], [3, 2], [3, 3]]], h=0.1),
        ),
    ],
)
def test_keywords_say_what_the_file_says(cli, tmp_path, toml_geometry, kwargs):
    msg = _cli_message(cli, tmp_path, f"dimension = 2\n[geometry]\n{toml_geometry}\n")
    with pytest.raises(ValueError) as e:
        bubblemesh.mesh(**kwargs)
    got = str(e.value)
    # the file's name (and a line number) stand where the call is named
    assert got.startswith("bubblemesh.mesh")
    assert got.split(": ", 1)[1] == msg.split(": ", 1)[1] or msg.endswith(got.split(": ", 1)[1]), (got, msg)


def test_unknown_keyword_is_named():
    with pytest.raises(ValueError, match="unknown field `iteratons`"):
        bubblemesh.mesh(LSHAPE, h=0.1, iteratons=3)


def test_a_wrong_type_names_the_key_not_a_line():
    with pytest.raises(ValueError) as e:
        bubblemesh.mesh(LSHAPE, h="a")
    assert str(e.value) == 'bubblemesh.mesh: size.h: invalid type: string "a", expected f64'
    with pytest.raises(ValueError, match="give h or a number size, not both"):
        bubblemesh.mesh(LSHAPE, h=0.1, size=0.2)


def test_bad_packing_value():
    with pytest.raises(ValueError, match=r"packing.damping_ratio = 0: must be positive"):
        bubblemesh.mesh(LSHAPE, h=0.1, damping_ratio=0.0)


def test_missing_file_and_bad_extension(tmp_path):
    with pytest.raises(ValueError, match="nothere.toml"):
        bubblemesh.load_problem(tmp_path / "nothere.toml")
    m = bubblemesh.mesh(LSHAPE, h=0.2)
    with pytest.raises(ValueError, match="m.xyz"):
        m.write(tmp_path / "m.xyz")
    assert not (tmp_path / "m.xyz").exists()


def test_bad_arrays():
    with pytest.raises(ValueError, match="points"):
        bubblemesh.delaunay([[0.0, 1.0, 2.0, 3.0]])
    with pytest.raises(ValueError, match="node index 7"):
        bubblemesh.Mesh([[0, 0], [1, 0], [0, 1]], [[0, 1, 7]])


def test_a_3d_solve_of_a_2d_problem(cantilever):
    p = bubblemesh.load_problem(cantilever)
    tet = bubblemesh.mesh(box=([0, 0, 0], [1, 1, 1]), h=0.5)
    with pytest.raises(ValueError, match="the mesh is 3D"):
        p.solve(tet)
