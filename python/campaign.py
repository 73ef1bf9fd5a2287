"""`python python/campaign.py FILE`: run a campaign (docs/campaigns.md)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from terrafmu_campaign.__main__ import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
