"""One chunk of samples on one Dask worker: one `terrafmu batch` process (the FMUs are
loaded once for the chunk), its answers written as one Parquet file, atomically."""

import json
import os
import subprocess
import uuid
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from .spec import METRICS


def chunk_path(out, k):
    return Path(out) / "chunks" / f"chunk-{k:05d}.parquet"


def schema(paths):
    fields = [pa.field("sample", pa.int64())]
    fields += [pa.field(p, pa.float64()) for p in paths]
    fields += [pa.field("status", pa.string()), pa.field("reason", pa.string())]
    for m in METRICS:
        kind = pa.bool_() if m in ("stalled", "stall_alarm") else pa.float64()
        fields.append(pa.field(m, kind))
    return pa.schema(fields)


def run_chunk(k, rows, job):
    """Run the samples `rows` [(index, [values…])] of chunk k; return the chunk file's path.
    A finished chunk (its file exists) is not run again."""
    target = chunk_path(job["out"], k)
    if target.exists():
        return str(target)
    cmd = [job["terrafmu"], "batch", job["scenario"], "--engine", job["engine"]]
    if job.get("step"):
        cmd += ["--step", repr(job["step"])]
    if job.get("fmus"):
        cmd += ["--fmus", job["fmus"]]
    requests = "".join(
        json.dumps({"sample": i, "set": dict(zip(job["paths"], values))}) + "\n"
        for i, values in rows
    )
    done = subprocess.run(cmd, input=requests, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"chunk {k}: terrafmu batch failed: {done.stderr.strip()}")
    answers = [json.loads(line) for line in done.stdout.splitlines() if line.strip()]
    if [a["sample"] for a in answers] != [i for i, _ in rows]:
        raise RuntimeError(f"chunk {k}: terrafmu batch answered {len(answers)} of {len(rows)} samples")
    columns = {f.name: [] for f in schema(job["paths"])}
    for (i, values), a in zip(rows, answers):
        columns["sample"].append(i)
        for p, v in zip(job["paths"], values):
            columns[p].append(v)
        columns["status"].append(a["status"])
        columns["reason"].append(a.get("reason"))
        summary = a.get("summary", {})
        for m in METRICS:
            columns[m].append(summary.get(m))
    table = pa.table(columns, schema=schema(job["paths"]))
    target.parent.mkdir(parents=True, exist_ok=True)
    # A worker killed mid-write leaves only a temporary file; the rename is atomic, and a
    # re-run of the task writes the same rows.
    tmp = target.with_name(f".{target.name}.{os.getpid()}.{uuid.uuid4().hex}")
    pq.write_table(table, tmp)
    os.replace(tmp, target)
    return str(target)
