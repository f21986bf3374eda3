"""cloudsky-dataset: render a labelled sky dataset from a spec, with Ray.

    cloudsky-dataset render SPEC OUT [--workers N] [--address RAY_ADDRESS] [--retries N]
    cloudsky-dataset check SPEC

Exit status: 0 done; 1 some samples failed (listed by index, and in OUT/failures.json);
2 a bad spec (the message names the field) or a run that cannot start.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import List, Optional

from ._run import DatasetError, run
from ._spec import SpecError, load


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="cloudsky-dataset", description="Render a labelled sky dataset with Ray "
                                     "(docs/datasets.md).")
    commands = parser.add_subparsers(dest="command", required=True)
    render = commands.add_parser("render", help="render SPEC into the folder OUT (resumes what is there)")
    render.add_argument("spec", help="the dataset spec (JSON, or YAML with PyYAML)")
    render.add_argument("out", help="the dataset folder")
    render.add_argument("--workers", type=int, default=None,
                        help="Ray actors, one renderer each (default: the cluster's CPUs / --cpus-per-worker)")
    render.add_argument("--address", default=None,
                        help="a Ray cluster to join (ray://head:10001, head:6379, auto); default: a local Ray")
    render.add_argument("--retries", type=int, default=2, help="tries after a sample's first failure (default 2)")
    render.add_argument("--cpus-per-worker", type=float, default=1.0, help="Ray CPUs per actor (default 1)")
    render.add_argument("--gpus-per-worker", type=float, default=0.0,
                        help="Ray GPUs per actor (default 0: place actors anywhere; each uses its node's GPU if any)")
    render.add_argument("--device", default=None, help="use the Vulkan device whose name contains this text")
    check = commands.add_parser("check", help="check SPEC and print it with every default filled in")
    check.add_argument("spec")
    args = parser.parse_args(argv)
    try:
        if args.command == "check":
            print(json.dumps(load(args.spec), indent=1))
            return 0
        if args.workers is not None and args.workers < 1:
            parser.error("--workers: at least 1")
        if args.retries < 0:
            parser.error("--retries: 0 or more")
        return run(args.spec, args.out, workers=args.workers, address=args.address, retries=args.retries,
                   cpus_per_worker=args.cpus_per_worker, gpus_per_worker=args.gpus_per_worker, device=args.device)
    except SpecError as e:
        print(f"cloudsky-dataset: {args.spec}: {e}", file=sys.stderr)
        return 2
    except (DatasetError, OSError) as e:
        print(f"cloudsky-dataset: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("cloudsky-dataset: interrupted; run the same command again to resume", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
