"""Run ``pgsel.distributed.rank_many`` on a local Ray cluster of 2 CPUs in an interpreter
of its own, for ``test_distributed.py``: Ray's runtime (its threads, finalizers and
child processes) stays out of the pytest process, whose GIL and signal tests must see
an interpreter with nothing else in it.

Usage: ``python ray_driver.py SPEC.json``. The spec holds ``items`` (``["path", p]`` for
a scene file, ``["pickle", p]`` for a pickled ``pgsel.Scene``) and ``kwargs`` for
``rank_many``; the rows are printed as one JSON list."""

from __future__ import annotations

import json
import pickle
import sys
from pathlib import Path


def main() -> None:
    import ray

    import pgsel.distributed as pd

    spec = json.loads(Path(sys.argv[1]).read_text())
    items = []
    for kind, value in spec["items"]:
        items.append(pickle.loads(Path(value).read_bytes()) if kind == "pickle" else value)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        rows = list(pd.rank_many(items, **spec.get("kwargs", {})))
    finally:
        ray.shutdown()
    sys.stdout.write(json.dumps(rows))


if __name__ == "__main__":
    main()
