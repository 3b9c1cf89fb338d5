"""Command line of runimpact.

``python -m runimpact scorecard [--json] [--ids ...] [--targets PATH]``
    Exit status: 0 when the scorecard was made and no study failed; 1 when a
    study raised (its entries have status ``error``; the scorecard is still
    printed and the tracebacks go to standard error); 2 for a usage error,
    an unknown target id or a missing targets file.
``python -m runimpact download-data [--dest DIR]``
    Download the RBDS trials the book reads (:func:`runimpact.data.download`:
    from the data set's figshare record, checked against its MD5 checksums,
    cached) and print the directory.  Exit status: 0 when every file is
    there; 2 for a usage error, a record that cannot be read or a file that
    fails its checksum (the message says which).
"""

from __future__ import annotations

import argparse
import logging
import sys

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``runimpact`` command."""
    parser = argparse.ArgumentParser(
        prog="runimpact", description="Models of running impact: command-line tools.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    sc = sub.add_parser(
        "scorecard", help="compute the reproduction scorecard",
        description="Run the reproduction studies and print one entry per target of the "
                    "targets file (values computed now, not stored).")
    sc.add_argument("--json", action="store_true", help="print JSON instead of a Markdown table")
    sc.add_argument("--ids", nargs="+", metavar="ID",
                    help="only these target ids (space- or comma-separated)")
    sc.add_argument("--targets", metavar="PATH",
                    help="targets CSV (default: $RUNIMPACT_TARGETS, else "
                         "../shared/reproduction-targets.csv searched upward)")
    dl = sub.add_parser(
        "download-data", help="download the RBDS trials the book reads",
        description="Download the RBDS trials the book's chapters read from the data set's "
                    "figshare record (each checked against the record's MD5 checksum; files "
                    "already there are not fetched again), and write subjects.csv.")
    dl.add_argument("--dest", metavar="DIR",
                    help="directory for the files (default: $RUNIMPACT_DATA, else the user's "
                         "cache, e.g. ~/.cache/runimpact/rbds, where the library finds them)")
    dl.add_argument("--api", metavar="URL", default=None,
                    help="figshare API address (default: the public figshare API)")
    dl.add_argument("--progress", action="store_true", help="show a progress bar (needs tqdm)")
    return parser


def _download_data(args) -> int:
    from . import data

    kwargs = {"path": args.dest, "progress": args.progress}
    if args.api:
        kwargs["api"] = args.api
    try:
        dest = data.download(**kwargs)
    except (data.DataNotFoundError, ValueError, OSError) as exc:
        print(f"runimpact download-data: error: {exc}", file=sys.stderr)
        return 2
    print(f"RBDS files in {dest}: {', '.join(data.BOOK_FILES)}, subjects.csv")
    try:
        found = data.data_dir()
    except data.DataNotFoundError:
        found = None
    if found != dest:
        where = "finds no data directory" if found is None else f"reads {found}"
        print(f"the library {where}: set {data.ENV_VAR}={dest} for it to read these files")
    return 0


def _scorecard(args) -> int:
    from .book import scorecard

    ids = None
    if args.ids:
        ids = [i for chunk in args.ids for i in chunk.split(",") if i]
    try:
        entries = scorecard.compute(ids, targets=args.targets)
    except (FileNotFoundError, KeyError, ValueError) as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"runimpact scorecard: error: {msg}", file=sys.stderr)
        return 2
    if args.json:
        print(scorecard.to_json(entries))
    else:
        print(scorecard.to_markdown(entries))
        counts = scorecard.summary(entries)
        print(", ".join(f"{k}: {v}" for k, v in counts.items()) + f" ({len(entries)} targets)")
    if scorecard.has_errors(entries):
        failed = [e.id for e in entries if e.status == scorecard.ERROR]
        print(f"runimpact scorecard: {len(failed)} target(s) failed: {', '.join(failed)}",
              file=sys.stderr)
        return 1
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the ``runimpact`` command.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status (see the module docstring).
    """
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING, stream=sys.stderr,
                        format="%(levelname)s %(name)s: %(message)s")
    if args.command == "scorecard":
        return _scorecard(args)
    if args.command == "download-data":
        return _download_data(args)
    raise AssertionError(f"unhandled command {args.command!r}")  # argparse requires one


if __name__ == "__main__":
    sys.exit(main())
