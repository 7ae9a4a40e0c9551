"""Issue 15: hostile URDF files through ``pgsel.Robot.from_urdf`` raise the right
exception classes, quickly, and never crash the interpreter (a 20k-deep URDF used to
segfault it)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

import pgsel


def nested(levels: int) -> str:
    return '<robot name="deep">\n' + "<a>" * levels + "</a>" * levels + "</robot>\n"


@pytest.mark.parametrize("levels", [20_000, 1_000_000])
def test_deep_nesting_is_a_limit_error(tmp_path: Path, levels: int):
    path = tmp_path / f"deep{levels}.urdf"
    path.write_text(nested(levels))
    start = time.monotonic()
    with pytest.raises(pgsel.LimitError) as e:
        pgsel.Robot.from_urdf(str(path), tcp="a")
    assert time.monotonic() - start < 10
    text = str(e.value)
    assert "nesting of XML elements" in text and "line 2" in text, text
    assert "xml_depth" in text, text
    assert isinstance(e.value, ValueError)


def test_deep_nesting_from_a_string_is_a_limit_error():
    with pytest.raises(pgsel.LimitError):
        pgsel.Robot.from_urdf_string(nested(20_000), tcp="a")


def test_entity_declarations_are_refused():
    text = '<?xml version="1.0"?>\n<!DOCTYPE r [\n<!ENTITY a "aaaa">\n]>\n<robot name="&a;"/>\n'
    with pytest.raises(pgsel.UrdfError) as e:
        pgsel.Robot.from_urdf_string(text, tcp="a", origin="lol.urdf")
    assert "<!ENTITY" in str(e.value) and "line 3" in str(e.value)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_dev_zero_is_a_limit_error_quickly():
    start = time.monotonic()
    with pytest.raises(pgsel.LimitError) as e:
        pgsel.Robot.from_urdf("/dev/zero", tcp="a")
    assert time.monotonic() - start < 20
    assert "/dev/zero" in str(e.value) and "urdf_bytes" in str(e.value)


def test_a_directory_is_an_io_error(tmp_path: Path):
    with pytest.raises(pgsel.PgselIOError) as e:
        pgsel.Robot.from_urdf(str(tmp_path), tcp="a")
    assert "is a directory" in str(e.value)


def test_a_word_in_a_number_is_named():
    text = """<robot name="r"><link name="base"/><link name="l1"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 zero 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""
    with pytest.raises(pgsel.UrdfError) as e:
        pgsel.Robot.from_urdf_string(text, tcp="l1")
    assert "joint 'j1' <origin>" in str(e.value)
    assert "'zero' is not a number" in str(e.value)
