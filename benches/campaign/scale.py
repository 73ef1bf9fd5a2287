"""Campaign throughput on this machine, as ratios measured in one run:
  bare     N separate `terrafmu run --json --no-plot` processes, one after the other
  serial   the campaign's chunks run one after the other in this process (no Dask), then
           merged and reported as a campaign does
  dask 1   the campaign on a local Dask cluster with 1 worker process
  dask 2   the same with 2 worker processes
Prints samples/s of each and the ratios the docs quote (docs/campaigns.md). Needs
`cargo build --release` and the FMUs.

    .venv/bin/python benches/campaign/scale.py [--samples 96] [--scenario scenarios/slope_ramp.toml]
"""

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))
from terrafmu_campaign import design, run, spec  # noqa: E402
from terrafmu_campaign.worker import run_chunk  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=96)
    ap.add_argument("--chunk-size", type=int, default=8)
    ap.add_argument("--campaign", default=str(ROOT / "scenarios" / "campaigns" / "soil_uncertainty.toml"))
    a = ap.parse_args()
    c = spec.load(a.campaign)
    c.samples, c.chunk_size = a.samples, a.chunk_size
    binary = run.terrafmu_binary()
    work = Path(tempfile.mkdtemp())
    values = design.samples(c)
    rates = {}
    t = time.perf_counter()
    for i in range(c.samples):
        cmd = [binary, "run", str(c.scenario), "--json", "--no-plot", "--out", str(work / "bare")]
        if c.step:
            cmd += ["--step", repr(c.step)]
        subprocess.run(cmd, check=True, capture_output=True)
    rates["bare"] = c.samples / (time.perf_counter() - t)
    c.out = work / "serial"
    job = run.job_of(c, binary)
    t = time.perf_counter()
    for k, rows in run.chunks_of(c, values):
        run_chunk(k, rows, job)
    run.merge(c, job, values)  # the merge and the report, as a campaign ends
    rates["serial"] = c.samples / (time.perf_counter() - t)
    from dask.distributed import Client, LocalCluster
    import logging

    for n in (1, 2):
        c.out = work / f"dask{n}"
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                          silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            t = time.perf_counter()
            run.run(c, client=client, terrafmu=binary, progress=False)
            rates[f"dask {n}"] = c.samples / (time.perf_counter() - t)
    shutil.rmtree(work)
    for k, r in rates.items():
        print(f"{k:8s} {r:7.2f} samples/s")
    print(f"serial / bare   {rates['serial'] / rates['bare']:.2f}  (FMUs loaded once per chunk instead of once per run)")
    print(f"dask 1 / serial {rates['dask 1'] / rates['serial']:.2f}  (the campaign's overhead: 1 - this)")
    print(f"dask 2 / dask 1 {rates['dask 2'] / rates['dask 1']:.2f}")


if __name__ == "__main__":
    main()
