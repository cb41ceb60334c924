"""`onlineq bench`: ns per step, update and run, the speed-up over the NumPy reference, and
local vs Ray (`onlineq.bench`)."""

from __future__ import annotations

import argparse
from typing import Any

from .parser import positive_int
from .paths import check_out_file

__all__ = ["register"]


def _bench(args: argparse.Namespace) -> int:
    from onlineq.bench import main as bench_main

    if args.json_out is not None:
        check_out_file(args.json_out, "--json")
    return bench_main(args)


def register(sub: Any) -> None:
    """Adds `bench` to the subcommands."""
    p = sub.add_parser("bench", help="measure ns per step, update and run; speed-up over NumPy")
    p.add_argument("--repeat", type=positive_int, default=5, help="measurements per figure")
    p.add_argument("--json", dest="json_out", default=None, help="also write the figures here")
    p.add_argument("--quick", action="store_true", help="smaller workloads")
    p.add_argument("--no-ray", action="store_true", help="skip the Ray vs local comparison")
    p.set_defaults(func=_bench)
