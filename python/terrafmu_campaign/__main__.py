"""Command line: `python -m terrafmu_campaign FILE [--scheduler tcp://HOST:PORT] [--workers N]`."""

import argparse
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
    print(f"wrote {merged} and {merged.parent / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
