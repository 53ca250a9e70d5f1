"""Does quality predict teaching? ``vtb inspect`` of each recipe's recordings against the
learned policies' strict success in the recipe table, as Spearman rank correlations.

Run: ``uv run python scripts/quality_vs_teaching.py --pool pump_bottle:demos-50=DIR ...
--results results/recipes/*/*.json``, one ``--pool TASK:RECIPE=FOLDER`` per dataset (the
recordings the recipe trained on); it prints Markdown (``study.analysis.quality_teaching``).
"""

from __future__ import annotations

import argparse
import sys

from core.errors import ConfigError, VtbError
from dataset.quality.inspection import inspect_data
from dataset.quality.outliers import require_iqr
from study.analysis.quality_teaching import correlate, dataset_quality, parse_pool, render
from study.analysis.result_loader import load_result_entries


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pool", action="append", default=[], metavar="TASK:RECIPE=FOLDER")
    parser.add_argument("--results", nargs="+", required=True, help="recipe JSON files")
    parser.add_argument("--iqr", type=float, default=1.5, help="IQR multiplier of the flags")
    parser.add_argument(
        "--include-incomplete", action="store_true", help="also read damaged recordings"
    )
    args = parser.parse_args(argv)
    try:
        require_iqr(args.iqr)
        pools = [parse_pool(p) for p in args.pool]
        if not pools:
            raise ConfigError("give at least one --pool TASK:RECIPE=FOLDER")
        entries = load_result_entries(args.results)
        qualities = [
            dataset_quality(task, recipe, inspect_data([folder], args.iqr, args.include_incomplete))
            for task, recipe, folder in pools
        ]
    except VtbError as exc:
        print(f"quality_vs_teaching: error: {exc}", file=sys.stderr)
        return 2
    print(render(qualities, correlate(qualities, entries)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
