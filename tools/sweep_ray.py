#!/usr/bin/env python3
"""The learning experiment as a sweep on Ray: one Ray task (one CPU) per slice of the
(learner, world, run) grid, then the merge.

    python tools/sweep_ray.py [--address ADDR] [--shards N] --out DIR [-- LEARNING FLAGS]

Each task runs ``aibo-nav experiment learning --shard K/N --out DIR FLAGS`` inside the worker
(the Rust command line of the installed ``aibo_nav`` package, with one rayon thread), and hands
the slice's ``shard.json`` back to this driver, which writes it into ``DIR/shard-K-of-N/``;
then ``aibo-nav experiment learning --merge DIR`` writes ``DIR/learning.json`` and
``DIR/learning.png``, equal to a single-process run with the same flags (timing aside). The runs'
own folders (logs, checkpoints) stay on the machine that ran them, under the same DIR.

A task whose worker died (a node lost, a process killed) is retried (``--max-retries``,
default 3); a retried slice resumes its runs from their checkpoints. A slice that fails for
another reason (a bad flag, a world file missing on that node) is not retried: the sweep stops
and says which slice and why; the finished slices stay, and running the sweep again redoes only
what is missing.

On a cluster (every node with the package installed: ``pip install ./python``):

    ray start --head                                   # on the head node
    ray start --address HEAD:6379                      # on each other node
    python tools/sweep_ray.py --address HEAD:6379 --out /shared/sweep -- --seed 10000

Without ``--address`` a local Ray is started with ``--num-cpus`` workers (default: all cores).
The flags after ``--`` are those of ``aibo-nav experiment learning`` (``--quick``, ``--runs``,
``--world``, ``--seed``, ``--actions open`` for a smoke test, ...), except ``--out``,
``--shard`` and ``--merge``, which the sweep sets.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

# Test hook: with this set to a file path, the first attempt of slice 1 kills its worker
# process (as a lost node would) after creating the file, so that tests see Ray retry it.
KILL_ONCE_ENV = "AIBO_NAV_SWEEP_KILL_ONCE"
RESERVED = ("--out", "--shard", "--merge")


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    if "--" in argv:
        split = argv.index("--")
        ours, flags = argv[:split], argv[split + 1 :]
    else:
        ours, flags = argv, []
    parser = argparse.ArgumentParser(
        prog="sweep_ray.py",
        usage="%(prog)s [--address ADDR] [--shards N] [--max-retries N] [--num-cpus N] "
        "--out DIR [-- LEARNING FLAGS]",
        description=__doc__.split("\n\n")[0],
        epilog="Flags after -- go to `aibo-nav experiment learning` (see its --help).",
    )
    parser.add_argument(
        "--address",
        help="the Ray cluster (HOST:PORT, or 'auto' for the one `ray start` made here); "
        "default: start a local Ray",
    )
    parser.add_argument(
        "--shards",
        type=int,
        help="slices of the grid, each a task of one CPU (default: the cluster's CPUs)",
    )
    parser.add_argument("--out", required=True, type=Path, help="the sweep's folder")
    parser.add_argument(
        "--max-retries",
        type=int,
        default=3,
        help="retries of a slice whose worker died (default: 3)",
    )
    parser.add_argument(
        "--num-cpus",
        type=int,
        help="CPUs of the local Ray (without --address; default: all cores)",
    )
    args = parser.parse_args(ours)
    for flag in flags:
        if flag.split("=")[0] in RESERVED:
            parser.error(f"{flag} after --: the sweep sets {', '.join(RESERVED)} itself")
    if args.shards is not None and args.shards < 1:
        parser.error(f"--shards {args.shards}: at least 1")
    if args.max_retries < 0:
        parser.error(f"--max-retries {args.max_retries}: at least 0")
    return args, flags


def run_slice(k: int, n: int, flags: list[str], out: str) -> str:
    """One slice, in a Ray worker: the Rust command line in-process; returns shard.json's
    text."""
    marker = os.environ.get(KILL_ONCE_ENV)
    if marker and k == 1 and not os.path.exists(marker):
        Path(marker).write_text("killed the first attempt of slice 1\n")
        os._exit(1)  # the worker dies: a system failure, which Ray retries
    import aibo_nav

    code = aibo_nav.cli("experiment", "learning", *flags, "--shard", f"{k}/{n}", "--out", out)
    if code != 0:
        raise RuntimeError(
            f"slice {k}/{n}: `aibo-nav experiment learning --shard {k}/{n}` exited {code} "
            "(its error is in the worker's log above)"
        )
    return (Path(out) / f"shard-{k}-of-{n}" / "shard.json").read_text()


def main(argv: list[str]) -> int:
    args, flags = parse_args(argv)
    import ray

    import aibo_nav

    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    # One rayon thread per task: Ray gives each task one CPU. The dictionary cache and the
    # graphics adapter choice travel with the job.
    env_vars = {"RAYON_NUM_THREADS": "1"}
    for name in ("XDG_CACHE_HOME", "WGPU_ADAPTER_NAME", "WGPU_BACKEND", KILL_ONCE_ENV):
        if os.environ.get(name):
            env_vars[name] = os.environ[name]
    init = {"runtime_env": {"env_vars": env_vars}, "log_to_driver": True}
    if args.address:
        ray.init(address=args.address, **init)
    else:
        ray.init(num_cpus=args.num_cpus, include_dashboard=False, **init)
    try:
        shards = args.shards or max(1, int(ray.cluster_resources().get("CPU", 1)))
        task = ray.remote(num_cpus=1, max_retries=args.max_retries)(run_slice)
        started = time.monotonic()
        pending = {}
        for k in range(1, shards + 1):
            if (out / f"shard-{k}-of-{shards}" / "shard.json").is_file():
                print(f"slice {k}/{shards}: finished before, kept")
                continue
            pending[task.remote(k, shards, flags, str(out))] = k
        print(f"{len(pending)} of {shards} slices submitted to Ray", flush=True)
        failed = []
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            k = pending.pop(done[0])
            try:
                text = ray.get(done[0])
            except Exception as e:  # a slice's own failure, or retries exhausted
                failed.append(k)
                print(f"slice {k}/{shards} failed: {e}", file=sys.stderr, flush=True)
                continue
            folder = out / f"shard-{k}-of-{shards}"
            folder.mkdir(exist_ok=True)
            tmp = folder / "shard.json.tmp"
            tmp.write_text(text)
            tmp.replace(folder / "shard.json")
            print(f"slice {k}/{shards} done ({time.monotonic() - started:.0f} s)", flush=True)
        if failed:
            print(
                f"slices {', '.join(f'{k}/{shards}' for k in sorted(failed))} failed; "
                "the others are kept: run the sweep again to redo only these",
                file=sys.stderr,
            )
            return 1
    finally:
        ray.shutdown()
    code = aibo_nav.cli("experiment", "learning", "--merge", str(out))
    if code == 0:
        print(f"merged {shards} slices: {out / 'learning.json'}")
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
