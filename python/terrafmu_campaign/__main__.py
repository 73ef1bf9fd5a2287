"""Command line: `python -m terrafmu_campaign FILE [--scheduler tcp://HOST:PORT] [--workers N]`."""

import argparse
import json
import sys

from . import run, spec


def main(argv=None):
    ap = argparse.ArgumentParser(prog="campaign", description=__doc__)
    ap.add_argument("file", help="campaign file (TOML, docs/campaigns.md)")
    ap.add_argument("--scheduler", help="a running Dask scheduler (default: a local cluster)")
    ap.add_argument("--workers", type=int, help="local cluster worker processes (default: one per core)")
    ap.add_argument("--out", help="output folder (overrides the file's)")
    ap.add_argument("--terrafmu", help="terrafmu binary (default: $TERRAFMU_BIN, target/release, PATH)")
    ap.add_argument("--fmus", help="folder with the system's FMUs (default: terrafmu's own search)")
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    try:
        campaign = spec.load(a.file)
        if a.out:
            from pathlib import Path

            campaign.out = Path(a.out)
        merged = run.run(campaign, scheduler=a.scheduler, workers=a.workers,
                         terrafmu=a.terrafmu, fmus=a.fmus, progress=not a.no_progress)
    except (spec.CampaignError, FileNotFoundError, RuntimeError) as e:
        print(f"campaign: error: {e}", file=sys.stderr)
        return 1
    print(table(json.loads((merged.parent / "summary.json").read_text())))
    print(f"wrote {merged}, {merged.parent / 'summary.json'} and the PNG plots beside them")
    return 0


def table(summary):
    """The summary as a text table: one row per kept metric."""
    lines = [f"{summary['campaign']}: {summary['finished']} of {summary['samples']} samples finished, "
             f"{summary['failed']} failed; P(stalled) = {_fmt(summary['probability_stalled'])}, "
             f"P(immobilised) = {_fmt(summary['probability_immobilised'])}",
             f"{'metric':24s} {'mean':>11s} {'sd':>11s} {'p5':>11s} {'median':>11s} {'p95':>11s}"]
    for m, st in summary["metrics"].items():
        if st is None:
            lines.append(f"{m:24s} {'(no value)':>11s}")
        elif "probability" in st:
            lines.append(f"{m:24s} P = {_fmt(st['probability'])}")
        else:
            lines.append(f"{m:24s} " + " ".join(f"{_fmt(st[k]):>11s}" for k in ("mean", "sd", "p5", "median", "p95")))
    return "\n".join(lines)


def _fmt(x):
    return "-" if x is None else f"{x:.4g}"


if __name__ == "__main__":
    sys.exit(main())
