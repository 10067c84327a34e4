# maherp.check and maherp.compile: diagnostics with their positions, errors as TaskError, paths,
# path-likes and task text.
import json
from pathlib import Path

import pytest

import maherp
from conftest import TASKS

# A task with two known problems; line and column of each are counted by hand below.
BAD = """task bad {
  sampling 10 Hz;
  streams arm;
  level 0 moves {
    label a on arm duration exactly(5 samples);
    label a on arm duration exactly(5 samples);
  }
}
"""


@pytest.mark.parametrize("name", ["coffee", "assembly", "handover", "reaching"])
def test_bundled_tasks_have_no_errors(name):
    ds = maherp.check(TASKS / f"{name}.task")
    assert [d for d in ds if d.severity == "error"] == []


def test_diagnostics_match_the_tool_json(tmp_path, cli):
    path = tmp_path / "bad.task"
    path.write_text(BAD)
    ours = maherp.check(str(path))
    theirs = json.loads(cli("check", path, "--json", check=False).stdout)["diagnostics"]
    assert len(ours) == len(theirs) > 0
    for d, j in zip(ours, theirs):
        assert d.code == j["code"]
        assert d.severity == j["severity"]
        assert d.message == j["message"]
    # The duplicate label is on line 6, its name at column 11 (counted in BAD above).
    dup = [d for d in ours if d.line == 6]
    assert dup and dup[0].severity == "error" and dup[0].column == 11
    assert dup[0].end.line == 6 and dup[0].end.column > dup[0].column
    assert "bad.task:6:11: error[" in str(dup[0])
    assert "6 |" in dup[0].text  # the source line is quoted


def test_text_and_path_give_the_same_diagnostics(tmp_path):
    path = tmp_path / "bad.task"
    path.write_text(BAD)
    by_path = [(d.code, d.line, d.column, d.message) for d in maherp.check(path)]
    by_text = [(d.code, d.line, d.column, d.message) for d in maherp.check(BAD)]
    assert by_path == by_text
    assert maherp.check(BAD, name="mine.task")[0].file == "mine.task"


def test_notes_have_positions_or_none(tmp_path):
    for d in maherp.check(BAD):
        for n in d.notes:
            assert isinstance(n.message, str)
            assert (n.start is None) == (n.line is None)


def test_compile_errors_raise_task_error_with_the_location():
    with pytest.raises(maherp.TaskError) as e:
        maherp.compile(BAD, name="bad.task")
    assert isinstance(e.value, ValueError) and isinstance(e.value, maherp.Error)
    assert str(e.value).startswith("bad.task:6:11: error[")
    assert any(d.severity == "error" for d in e.value.diagnostics)


def test_compile_from_text_equals_compile_from_path():
    path = TASKS / "coffee.task"
    a = maherp.compile(path)
    b = maherp.compile(path.read_text(), name=str(path))
    assert a == b
    assert a.source_file == str(path)


def test_missing_file_and_wrong_type():
    with pytest.raises(FileNotFoundError):
        maherp.check("/nonexistent/x.task")
    with pytest.raises(TypeError):
        maherp.check(42)
