"""Issue 15: Ctrl-C during a long ``pgsel.rank`` raises ``KeyboardInterrupt`` within a
second and leaves a working interpreter; a Rust panic, also one inside a ranking thread,
is ``pgsel.InternalError``, never an abort."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import pgsel

REPO = Path(__file__).resolve().parents[3]
CYLINDER = REPO / "assets/scenes/cylinder_pick_place.yaml"


def long_scene(path: Path, copies: int = 20, dt: str = "0.0005") -> Path:
    """The cylinder scene with a 0.5 ms step (6001 samples) and its 25 grasps repeated
    ``copies`` times under new ids: tens of seconds of ranking."""
    text = CYLINDER.read_text().replace("dt: 0.03", f"dt: {dt}")
    head, rest = text.split("grasps:\n", 1)
    grasps, tail = rest.split("obstacles:", 1)
    body = "".join(grasps.replace("{id: side-", f"{{id: r{k}-side-") for k in range(copies))
    path.write_text(f"{head}grasps:\n{body}obstacles:{tail}")
    return path


CHILD = textwrap.dedent(
    """
    import sys, time
    import pgsel
    scene = pgsel.Scene.load(sys.argv[1])
    print("ranking", flush=True)
    start = time.monotonic()
    try:
        pgsel.rank(scene)
    except KeyboardInterrupt:
        print(f"interrupted after {time.monotonic() - start:.3f}", flush=True)
        # The interpreter and the module still work.
        assert pgsel.Robot.panda().dof == 7
        print("ok", flush=True)
        sys.exit(0)
    print("finished", flush=True)
    sys.exit(3)
    """
)


@pytest.mark.skipif(os.name != "posix", reason="sends SIGINT")
def test_keyboard_interrupt_stops_a_long_rank_within_a_second(tmp_path):
    scene = long_scene(tmp_path / "long.yaml")
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(scene)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "ranking"
        time.sleep(1.0)
        assert child.poll() is None, "the ranking ended before the signal"
        child.send_signal(signal.SIGINT)
        sent = time.monotonic()
        line = child.stdout.readline().strip()
        lag = time.monotonic() - sent
        print(f"KeyboardInterrupt {lag:.3f} s after SIGINT ({line})")
        assert line.startswith("interrupted"), (line, child.stderr.read())
        assert lag < 1.0, f"KeyboardInterrupt came {lag:.3f} s after SIGINT"
        # Read on through the same buffered reader: "ok" may already sit in its buffer
        # beside the "interrupted" line (communicate() reads the pipe underneath it).
        ok = child.stdout.readline().strip()
        rest, err = child.communicate(timeout=30)
        assert (ok, rest.strip()) == ("ok", ""), (ok, rest, err, child.returncode)
        assert child.returncode == 0, err
        assert "panicked" not in err, err
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()


def test_rust_panic_is_internal_error():
    with pytest.raises(pgsel.InternalError, match="boom"):
        pgsel._pgsel._panic_for_test("boom")


def test_panic_in_a_ranking_thread_is_internal_error():
    scene = pgsel.Scene.load(CYLINDER)
    with pytest.raises(pgsel.InternalError, match="test panic in a ranking thread"):
        pgsel._pgsel._panic_in_rank_for_test(scene)
    # The interpreter, the module and the rayon pool still work afterwards.
    r = pgsel.rank(scene)
    assert len(r) == 25 and r.best is not None


def test_ik_budgets_over_the_limits_are_limit_errors():
    # 10⁹ restarts toward a pose the arm cannot reach would run for days: refused at once.
    panda = pgsel.Robot.panda()
    target = panda.fk(panda.default_seed)
    target[2, 3] += 0.5
    start = time.monotonic()
    with pytest.raises(pgsel.LimitError, match="ik_restarts"):
        panda.ik(target, restarts=10**9)
    with pytest.raises(pgsel.LimitError, match="ik_iterations"):
        panda.ik(target, max_iterations=10**9)
    assert time.monotonic() - start < 1.0
