#!/usr/bin/env python3
# mypy: disallow-untyped-calls=False
"""Runs a ``rollout envelope`` grid on a Dask cluster and writes what the command writes.

    dask_envelope.py SCENARIO --vary KEY=FROM:TO:STEP... --out DIR [--set KEY=VALUE...]
                     [--monte-carlo N] [--seed S] [--refine T]
                     [--scheduler ADDRESS | --workers N] [--chunk C] [--plant batched|scalar]

The grid is the command's (``rollout.Grid``: the same checks, case order and overrides); the
cases go to the cluster in chunks of C, each worker running its chunk through the rollout
library with the GIL released, and the rows come back in case order to be written by the same
code as ``rollout envelope``. Each chunk runs on the batched plant (several runs per SIMD
instruction) unless ``--plant scalar``; the rows are the same to the bit: ``DIR/envelope.csv`` is byte-identical to the command's with the
same arguments (and so are its grid, ``envelope.json``, and ``summary.json``; ``rollout envelope
merge DIR --out DIR`` reads the CSV and ``envelope.json`` back and draws the plots; a
``--refine`` bisection runs here, on the client, as the command runs it after the grid). Without ``--scheduler`` a
``LocalCluster`` of N single-threaded worker processes is started (N: all cores); with it, the
scheduler at ADDRESS is used (``dask scheduler`` / ``dask worker ADDRESS`` on the machines, or a
``dask_jobqueue.SLURMCluster``'s address). Every worker needs the ``rollout`` package
(``pip install ./python``) and the scenario, aircraft and pilot files at the same paths.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any

import rollout


def run_chunk(grid: rollout.Grid, cases: list[int], plant: str = "batched") -> list[dict[str, Any]]:
    """The rows of ``cases``, run on a worker's one thread on ``plant``."""
    return grid.run_cases(cases, plant)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="scenario file (configs/scenarios/*.toml)")
    p.add_argument("--vary", action="append", required=True, metavar="KEY=FROM:TO:STEP",
                   help="a varied key; repeat for a grid, first slowest")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a value in every case")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--monte-carlo", type=int, default=None, metavar="N",
                   help="repeat each cell with N turbulence seeds")
    p.add_argument("--seed", type=int, default=1, help="the Monte Carlo base seed")
    p.add_argument("--refine", type=float, default=None, metavar="T",
                   help="refine each row's limit by bisection to T (runs on the client)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running scheduler, e.g. tcp://host:8786")
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="workers of the LocalCluster (default: all cores)")
    p.add_argument("--chunk", type=int, default=None, metavar="C",
                   help="cases per task (default: about 8 tasks per worker)")
    p.add_argument("--plant", choices=["batched", "scalar"], default="batched",
                   help="the plant that steps the runs (default: batched)")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    a = parse_args(argv)
    try:
        grid = rollout.Grid(a.scenario, a.vary, a.set, a.monte_carlo, a.seed, a.refine)
    except rollout.RolloutError as e:
        print(f"dask_envelope: error: {e}", file=sys.stderr)
        return 2
    from dask.distributed import Client, LocalCluster

    cluster = None
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        n = a.workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        workers = max(1, len(client.scheduler_info()["workers"]))
        chunk = a.chunk or max(1, grid.cases // (8 * workers))
        chunks = [list(range(i, min(i + chunk, grid.cases))) for i in range(0, grid.cases, chunk)]
        start = time.perf_counter()
        g = client.scatter(grid, broadcast=True)
        futures = client.map(run_chunk, [g] * len(chunks), chunks, [a.plant] * len(chunks), pure=False)
        try:
            rows = [row for part in client.gather(futures) for row in part]
        except rollout.RolloutError as e:
            print(f"dask_envelope: error: {e}", file=sys.stderr)
            return 1
        t = time.perf_counter() - start
        print(f"dask_envelope: {grid.cases} cases in {t:.2f} s ({grid.cases / max(t, 1e-9):.1f} cases/s) "
              f"on {workers} workers, {len(chunks)} tasks", file=sys.stderr)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    try:
        grid.write(rows, a.out, a.plant)
    except rollout.RolloutError as e:
        print(f"dask_envelope: error: {e}", file=sys.stderr)
        return 1
    print(f"dask_envelope: wrote {os.path.join(a.out, 'envelope.csv')}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
