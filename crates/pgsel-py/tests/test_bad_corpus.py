"""The bad-input corpus of ``tests/bad/`` (issue 15; ``docs/bad-inputs.md``) through Python.

For every case with a ``python`` expectation, ``pgsel.Scene.load(path)`` (or
``pgsel.Robot.from_urdf(path)`` when ``call`` is ``urdf``) runs in a child interpreter,
under a 4 GiB address-space limit and a time bound, so that a segfault, an abort or a hang
is reported rather than taking the test run down. It must raise the exception class named
(one of a list will do) with every keyword in its message; ``ok`` means it loads, and with
``infeasible`` that ``pgsel.rank`` finds every grasp infeasible with that reason.

A case whose ``python.status`` is ``fails-today: ...`` is an expected failure (xfail)
unless ``PGSEL_BAD_STRICT=1``.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
CORPUS = REPO / "tests/bad"
CASES = json.loads((CORPUS / "cases.json").read_text())["cases"]
PY_CASES = [c for c in CASES if "python" in c]
STRICT = os.environ.get("PGSEL_BAD_STRICT") == "1"
MEMORY = 4 << 30
TIMEOUT_S = 60

# The child: load, print one JSON line with the outcome.
CHILD = r"""
import json, sys
import pgsel
spec = json.loads(sys.argv[1])
try:
    if spec["call"] == "urdf":
        pgsel.Robot.from_urdf(spec["path"])
        out = {"class": "ok"}
    else:
        scene = pgsel.Scene.load(spec["path"])
        out = {"class": "ok"}
        if spec.get("infeasible"):
            r = pgsel.rank(scene)
            out["feasible"] = [bool(f) for f in r.feasible]
            out["reasons"] = [None if x is None else x.get("code") for x in r.reasons]
            out["best"] = r.best
except BaseException as e:
    out = {"class": type(e).__name__, "message": str(e)}
print("RESULT " + json.dumps(out))
"""


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def _setup(case_dir: Path, steps: list[dict]) -> None:
    for step in steps:
        if "write" in step:
            p = case_dir / step["write"]
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text("".join(text * n for text, n in step["parts"]))
        elif "symlink" in step:
            os.symlink(step["to"], case_dir / step["symlink"])
        elif "fifo" in step:
            os.mkfifo(case_dir / step["fifo"])
        else:
            raise AssertionError(f"unknown setup step {step}")


@pytest.fixture(scope="module")
def corpus(tmp_path_factory) -> Path:
    """A temporary copy of tests/bad (setup steps write into it)."""
    root = tmp_path_factory.mktemp("bad") / "bad"
    shutil.copytree(CORPUS, root)
    return root


def _problems(case: dict, corpus: Path) -> list[str]:
    exp = case["python"]
    case_dir = corpus / case["name"]
    case_dir.mkdir(exist_ok=True)
    _setup(case_dir, case.get("setup", []))
    path = exp.get("path", case["scene"])
    path = path if os.path.isabs(path) else str(corpus / path)
    spec = {"call": exp.get("call", "scene"), "path": path, "infeasible": exp.get("infeasible")}
    try:
        p = subprocess.run(
            [sys.executable, "-c", CHILD, json.dumps(spec)],
            capture_output=True,
            text=True,
            timeout=TIMEOUT_S,
            preexec_fn=_limit_memory,
            cwd=corpus,
        )
    except subprocess.TimeoutExpired:
        return [f"timed out after {TIMEOUT_S} s (killed)"]
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
    if p.returncode != 0 or not lines:
        return [f"the interpreter died (status {p.returncode}): {p.stderr[-600:]}"]
    got = json.loads(lines[-1][len("RESULT ") :])
    problems = []
    want = exp["class"] if isinstance(exp["class"], list) else [exp["class"]]
    if got["class"] not in want:
        problems.append(f"{got['class']} ({got.get('message', '')[:400]}), want {' or '.join(want)}")
    message = got.get("message", "")
    for k in exp.get("keywords", []):
        any_of = k if isinstance(k, list) else [k]
        if got["class"] != "ok" and not any(a in message for a in any_of):
            problems.append(f"message lacks {k!r}: {message[:400]}")
    for bad in ("panicked", "RUST_BACKTRACE", "internal error"):
        if bad.lower() in (message + p.stderr).lower():
            problems.append(f"{bad!r} in the output")
    code = exp.get("infeasible")
    if code and got["class"] == "ok":
        if got["best"] is not None or any(got["feasible"]) or set(got["reasons"]) != {code}:
            problems.append(f"want every grasp infeasible with {code}: {got}")
    return problems


@pytest.mark.parametrize("case", PY_CASES, ids=[c["name"] for c in PY_CASES])
def test_bad_input(case: dict, corpus: Path) -> None:
    problems = _problems(case, corpus)
    status = case["python"].get("status", "pass")
    if problems and status.startswith("fails-today") and not STRICT:
        pytest.xfail(f"{status}: {'; '.join(problems)}")
    assert not problems, f"{case['name']} ({case.get('note', '')}): " + "; ".join(problems)


def test_manifest() -> None:
    """Every case has a known status; at least 60 cases go through Python."""
    assert len(PY_CASES) >= 60
    for c in PY_CASES:
        s = c["python"].get("status", "")
        assert s == "pass" or s.startswith("fails-today: "), (c["name"], s)
        assert c["python"]["class"], c["name"]
