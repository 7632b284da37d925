"""Sweeps spread over a Ray cluster.

:func:`sweep` cuts the grid into contiguous row ranges ("shards") and runs each as a
Ray task, on whatever cluster ``ray.init`` reached: a local one (the default when Ray
is not yet initialised), or a remote one with ``ray.init(address=...)``. Concatenated
in order, the shards are exactly the single-process :func:`snakec.sweep`: every point
is computed by the same code, deterministically. A task whose worker dies is retried
by Ray (``max_retries``), so a lost worker costs time, not rows.

On Slurm or Kubernetes, start the cluster with Ray's own launchers (the ``ray up``
cluster launcher, Slurm's ``ray start --head`` / ``ray start --address`` pattern, or
KubeRay's RayCluster) and call this with ``ray.init(address="auto")`` from the head
node. snakec needs only to be installed in every worker's environment.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from . import DesignLike, _format, _prepare, _result, _source

__all__ = ["sweep"]


def _shard(name: str, text: str, overrides: list[str], vary: Mapping[str, Any], metrics, lo: int, hi: int):
    """One shard's rows lo..hi, computed on a worker."""
    from . import Design, _prepare

    _, plan = _prepare(Design(name, text, tuple(overrides)), vary, metrics, None)
    return plan.run(lo, hi)


def sweep(
    design: DesignLike,
    vary: Mapping[str, Any],
    metrics: Sequence[str] | None = None,
    overrides: Mapping[str, Any] | None = None,
    *,
    shards: int | None = None,
    max_retries: int = 3,
    format: str = "auto",
):
    """:func:`snakec.sweep` as ``shards`` Ray tasks (default: one per CPU in the
    cluster, at most one per 1,000 points). The design is checked here first, so a bad
    design raises DesignError before any task starts."""
    import ray

    if shards is not None and (isinstance(shards, bool) or not isinstance(shards, int) or shards < 1):
        raise ValueError(f"shards must be a positive int, not {shards!r}")
    d = _source(design, overrides)
    _, plan = _prepare(d, vary, metrics, None)
    if not ray.is_initialized():
        ray.init()
    total = plan.total
    if shards is None:
        shards = max(1, min(int(ray.cluster_resources().get("CPU", 1)), total // 1000 or 1))
    shards = max(1, min(shards, total)) if total else 1
    task = ray.remote(max_retries=max_retries)(_shard)
    refs = [
        task.remote(d.name, d.text, list(d.overrides), dict(vary), metrics, total * k // shards, total * (k + 1) // shards)
        for k in range(shards)
    ]
    return _format(_result(plan.columns, ray.get(refs), plan.words), format)
