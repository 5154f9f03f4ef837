"""jointsynth.read_table / parse_table (jointsynth/_tables.py): every column by its header, whatever
is there; dtypes by content (float64 with NaN for empty cells, bool, str); repeated names made unique
as pandas does; a ragged row or a missing file is a jointsynth.Error naming the file and line."""
import math

import numpy as np
import pytest

import jointsynth as js
from jointsynth._tables import parse_table, transforms_from_table


def test_every_column_by_header_and_dtypes():
    text = ("step,x_mm,f,stop_reason,feasible,new_column_appended\n"
            "-1,0.5,2,converged,true,7\n"
            "0,,,infeasible,false,\n")
    t = parse_table(text, "path.csv")
    assert t.dtype.names == ("step", "x_mm", "f", "stop_reason", "feasible", "new_column_appended")
    assert t.shape == (2,)
    assert t.dtype["step"] == np.float64 and t.dtype["f"] == np.float64
    assert t.dtype["feasible"] == np.bool_
    assert t.dtype["stop_reason"].kind == "U"
    assert t["x_mm"][0] == 0.5 and math.isnan(t["x_mm"][1])
    assert list(t["stop_reason"]) == ["converged", "infeasible"]
    assert list(t["feasible"]) == [True, False]
    assert t["new_column_appended"][0] == 7 and math.isnan(t["new_column_appended"][1])


def test_repeated_names_get_suffixes_and_numbers_read_back_exactly():
    t = parse_table("yaw_deg,roll_deg,yaw_deg,yaw_deg\n0.1,0.30000000000000004,1e-300,-0\n")
    assert t.dtype.names == ("yaw_deg", "roll_deg", "yaw_deg.1", "yaw_deg.2")
    assert t["roll_deg"][0] == 0.30000000000000004
    assert t["yaw_deg.1"][0] == 1e-300


def test_an_empty_table_keeps_its_columns():
    t = parse_table("a,b\n")
    assert t.shape == (0,) and t.dtype.names == ("a", "b")


def test_errors_name_the_file_line_and_field(tmp_path):
    with pytest.raises(js.Error) as e:
        parse_table("a,b\n1,2\n3\n", "run/path.csv")
    assert (e.value.file, e.value.line, e.value.field) == ("run/path.csv", 3, "columns")
    assert str(e.value) == "run/path.csv:3: columns: expected 2 fields, got 1"
    with pytest.raises(js.Error) as e:
        js.read_table(tmp_path / "missing.csv")
    assert e.value.file == str(tmp_path / "missing.csv") and "no such file" in str(e.value)
    with pytest.raises(js.Error) as e:
        transforms_from_table(parse_table("step,m00\n1,1\n"), "t.csv")
    assert e.value.field == "header" and "m33" in e.value.message


def test_transforms_become_n_by_4_by_4():
    header = "step," + ",".join(f"m{r}{c}" for r in range(4) for c in range(4))
    m = np.arange(16, dtype=float).reshape(4, 4)
    row = "2.5," + ",".join(repr(v) for v in m.ravel())
    steps, matrices = transforms_from_table(parse_table(f"{header}\n{row}\n{row}\n"), "t.csv")
    assert steps.shape == (2,) and matrices.shape == (2, 4, 4) and matrices.dtype == np.float64
    assert np.array_equal(matrices[1], m)
