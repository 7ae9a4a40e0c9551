"""Rank many scenes on a Ray cluster (``docs/batch.md#ray``).

``pip install "pgsel[ray]"``, then::

    import pgsel.distributed as pd
    for row in pd.rank_many(["data/a.yaml", "data/b.yaml"], address="auto"):
        print(row["scene"], row["status"], row.get("best"))

Each row is the line ``pgsel rank-many`` writes for the scene, as a dict: the ``rank``
document (``docs/output.md``) plus ``scene``, ``status`` (``"ok"``), ``seconds`` and
``warnings``; or, for a scene that fails, ``status: "error"`` with ``kind`` and
``error`` (the message ``pgsel rank`` prints). Rows come back as tasks finish.

How the work is split: the scenes are cut into batches of ``batch_size``; each batch is
one Ray task asking ``cpus_per_task`` CPUs, which ranks its scenes in parallel (and their
grasps, nested) on a rayon pool of exactly the CPUs Ray assigned it, so nothing
oversubscribes a node. A scene given as a path is loaded on the driver and shipped with
the bytes of every file it read (scene, URDF, grasp files, meshes), so workers need no
shared file system (``ship_files=False`` sends the path instead, for a file system every
node sees). A worker process keeps each robot model it built for the next scenes and
tasks. Results equal a local :func:`pgsel.rank` of the same scene, bit for bit.
"""

from __future__ import annotations

import json
import os
from collections import deque
from typing import Any, Dict, Iterable, Iterator, List, Optional, Union

try:
    import ray
except ImportError as e:  # pragma: no cover - exercised by a test with ray hidden
    raise ImportError(
        'pgsel.distributed needs Ray: pip install "pgsel[ray]" (or pip install ray)'
    ) from e

from . import _pgsel

SceneLike = Union[str, "os.PathLike[str]", _pgsel.Scene]

__all__ = ["rank_many", "rank_batch"]


def _assigned_cpus(default: int) -> int:
    """The CPUs Ray assigned the running task (whole CPUs, at least 1)."""
    try:
        cpus = ray.get_runtime_context().get_assigned_resources().get("CPU")
    except Exception:  # noqa: BLE001 - outside a task: the caller's default
        cpus = None
    if not cpus:
        return max(1, default)
    return max(1, int(cpus))


def rank_batch(
    items: List[Any],
    weights: Any = None,
    threads: Optional[int] = None,
    trajectories: bool = False,
) -> List[Dict[str, Any]]:
    """Rank a batch here, on a pool of ``threads`` (default: every core): the rows of
    :func:`rank_many` in the order of ``items`` (``Scene`` objects or paths)."""
    lines = _pgsel._rank_lines(list(items), weights, threads, trajectories)
    return [json.loads(line) for line in lines]


@ray.remote
def _rank_task(items, weights, cpus, trajectories):
    return rank_batch(items, weights, _assigned_cpus(cpus), trajectories)


def _error_row(scene: str, e: BaseException) -> Dict[str, Any]:
    kind = {
        "SceneError": "scene",
        "UrdfError": "urdf",
        "GraspFileError": "grasp_file",
        "PgselIOError": "io",
        "LimitError": "limit",
        "ArgumentError": "argument",
        "FrameError": "frame",
        "NumericalError": "numerical",
    }.get(type(e).__name__, "internal")
    return {
        "scene": scene,
        "status": "error",
        "kind": kind,
        "error": str(e),
        "seconds": {},
    }


def rank_many(
    scenes: Iterable[SceneLike],
    *,
    address: Optional[str] = None,
    batch_size: int = 8,
    cpus_per_task: int = 2,
    max_in_flight: Optional[int] = None,
    weights: Any = None,
    trajectories: bool = False,
    ship_files: bool = True,
    init_kwargs: Optional[Dict[str, Any]] = None,
) -> Iterator[Dict[str, Any]]:
    """Rank ``scenes`` (paths or :class:`pgsel.Scene` objects) on Ray; yield one row per
    scene as its task finishes (completion order; each row names its ``scene``).

    ``address``: the cluster (``"auto"``, ``"ray://head:10001"``); Ray's own default
    (a local cluster, or ``RAY_ADDRESS``) when ``None``. Ray is initialised only when
    it is not already. ``batch_size`` scenes per task, each task on ``cpus_per_task``
    CPUs; at most ``max_in_flight`` tasks submitted at once (default: twice the
    cluster's CPUs over ``cpus_per_task``), so an iterator of scenes is read as the work
    goes and memory stays flat. ``weights`` override every scene's (as in
    :func:`pgsel.rank`); ``trajectories`` adds each grasp's joint trajectory to the
    rows. ``ship_files=False`` sends paths instead of files (a shared file system).

    A scene that fails (a missing file, an invalid scene, a mesh that does not load)
    comes back as an error row; the others go on.
    """
    if batch_size < 1:
        raise ValueError(f"batch_size: expected >= 1, got {batch_size}")
    if cpus_per_task < 1:
        raise ValueError(f"cpus_per_task: expected >= 1, got {cpus_per_task}")
    if not ray.is_initialized():
        ray.init(address=address, **(init_kwargs or {}))
    if max_in_flight is None:
        total = int(ray.cluster_resources().get("CPU", cpus_per_task))
        max_in_flight = max(1, 2 * total // cpus_per_task)
    task = _rank_task.options(num_cpus=cpus_per_task)
    pending: deque = deque()
    in_flight: list = []

    def batches() -> Iterator[List[Any]]:
        batch: List[Any] = []
        for s in scenes:
            if isinstance(s, _pgsel.Scene) or not ship_files:
                batch.append(s if isinstance(s, _pgsel.Scene) else os.fspath(s))
            else:
                path = os.fspath(s)
                try:
                    batch.append(_pgsel.Scene.load(path))
                except _pgsel.PgselError as e:
                    pending.append(_error_row(path, e))
                    continue
            if len(batch) == batch_size:
                yield batch
                batch = []
        if batch:
            yield batch

    source = batches()
    exhausted = False
    while True:
        while not exhausted and len(in_flight) < max_in_flight:
            try:
                b = next(source)
            except StopIteration:
                exhausted = True
                break
            in_flight.append(task.remote(b, weights, cpus_per_task, trajectories))
        while pending:
            yield pending.popleft()
        if not in_flight:
            if exhausted:
                return
            continue
        done, in_flight = ray.wait(in_flight, num_returns=1)
        for row in ray.get(done[0]):
            yield row
