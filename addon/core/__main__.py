"""Command line: ``python -m addon.core <command> ...`` (analyze, animate, report, speak, align)."""
from __future__ import annotations

import argparse
import importlib
import sys

from .errors import LafalError

COMMANDS = ("analyze", "animate", "report", "speak", "align")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m addon.core",
                                     description="Lafal: Indonesian text to timed phonemes, visemes and lip-sync curves.")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        mod = importlib.import_module(f".commands.{name}", __package__)
        p = sub.add_parser(name, help=(mod.__doc__ or "").strip().splitlines()[0])
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except LafalError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
