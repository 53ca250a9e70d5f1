"""``vtb gallery``: every episode at a glance, as a static page."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _cmd_gallery(args: argparse.Namespace) -> int:
    from dataset.quality.outliers import require_iqr
    from viewer.gallery.manifest import require_gallery_target

    require_iqr(args.iqr)
    require_gallery_target(Path(args.out))
    from viewer.gallery.build import build_gallery

    report = build_gallery(
        args.data,
        args.out,
        iqr=args.iqr,
        rrd=args.rrd,
        include_incomplete=args.include_incomplete,
        title=args.title,
        log=(lambda line: None) if args.quiet else (lambda line: print(line, file=sys.stderr)),
    )
    print(
        f"wrote {report.page}: {report.cards} cards, {report.thumbnails} thumbnails, "
        f"{report.rrd_files} .rrd files; open it in a browser (file:// works)"
    )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "gallery",
        help="a static page with one card per episode: thumbnail, sparklines, badges, filters",
        description="Each card: the left camera at the peak z offset, sparklines of the z "
        "force and z offset, badges for the outcome and the outlier flags (as vtb inspect), "
        "and the command that opens the episode in Rerun. Sort and filter by any metric in "
        "the page. No server: it opens from file:// and from python -m http.server. OUT is "
        "replaced only if it is a gallery (it holds vtb-gallery.json).",
    )
    p.add_argument("data", nargs="+", help="recordings (files or folders) or one export root")
    p.add_argument("--out", required=True, help="gallery folder (new, empty, or a gallery)")
    p.add_argument("--iqr", type=float, default=1.5, help="IQR multiplier k (default 1.5)")
    p.add_argument(
        "--rrd",
        action="store_true",
        help="also write each episode's .rrd into OUT/rrd (slower; otherwise each card says "
        "the vtb view command)",
    )
    p.add_argument(
        "--include-incomplete",
        action="store_true",
        help="also show damaged and unfinished (.partial) recordings",
    )
    p.add_argument("--title", default="", help="page title (default: the inputs)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=_cmd_gallery)
