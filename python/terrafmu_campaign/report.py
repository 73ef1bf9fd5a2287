"""What a campaign writes beside results.parquet: summary.json and PNG plots.

summary.json: counts (finished, failed with their reasons), per kept metric its statistics
over the finished samples, the probabilities of immobilisation and of stalling overall and
per quintile of each varied quantity, and for a sobol design the first-order and total
indices (SALib) of every kept float metric, for a morris design μ* and σ."""

import json
import math
from collections import Counter

import numpy as np

FLOAT_METRICS_FOR_INDICES = ("distance_m", "motor_energy_j", "final_speed_m_per_s", "max_slip")


def _stats(x):
    x = np.asarray([v for v in x if v is not None and math.isfinite(v)], dtype=float)
    if len(x) == 0:
        return None
    q = np.quantile(x, [0.05, 0.5, 0.95])
    return {"n": int(len(x)), "mean": float(x.mean()), "sd": float(x.std(ddof=1)) if len(x) > 1 else 0.0,
            "min": float(x.min()), "p5": float(q[0]), "median": float(q[1]), "p95": float(q[2]),
            "max": float(x.max())}


def _clean(o):
    """NaN → None and numpy scalars → Python ones, so that summary.json is strict JSON."""
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, list):
        return [_clean(v) for v in o]
    return o


def summarise(campaign, table):
    d = table.to_pydict()
    ok = [s == "ok" for s in d["status"]]
    n_ok = sum(ok)
    immobilised = [ok_i and v is not None for ok_i, v in zip(ok, d["immobilised_at_s"])]
    stalled = [ok_i and bool(v) for ok_i, v in zip(ok, d["stalled"])]
    summary = {
        "campaign": campaign.name,
        "design": campaign.design,
        "seed": campaign.seed,
        "samples": len(ok),
        "finished": n_ok,
        "failed": len(ok) - n_ok,
        "failure_reasons": dict(Counter(r for r, o in zip(d["reason"], ok) if not o)),
        "probability_immobilised": sum(immobilised) / n_ok if n_ok else None,
        "probability_stalled": sum(stalled) / n_ok if n_ok else None,
        "metrics": {},
        "versus": {},
    }
    for m in campaign.metrics:
        col = d[m]
        if m in ("stalled", "stall_alarm"):
            vals = [bool(v) for v, o in zip(col, ok) if o]
            summary["metrics"][m] = {"probability": sum(vals) / len(vals) if vals else None}
        else:
            summary["metrics"][m] = _stats([v for v, o in zip(col, ok) if o])
    for q in campaign.vary:
        x = np.asarray(d[q.path], dtype=float)
        edges = np.quantile(x, np.linspace(0, 1, 6))
        rows = []
        for lo, hi in zip(edges[:-1], edges[1:]):
            inside = [(lo <= xi <= hi) and o for xi, o in zip(x, ok)]
            n = sum(inside)
            rows.append({
                "from": float(lo), "to": float(hi), "n": n,
                "probability_immobilised": sum(a and b for a, b in zip(inside, immobilised)) / n if n else None,
                "probability_stalled": sum(a and b for a, b in zip(inside, stalled)) / n if n else None,
            })
        summary["versus"][q.path] = rows
    if campaign.design in ("sobol", "morris"):
        summary["sensitivity"] = _sensitivity(campaign, d, ok)
    return _clean(summary)


def _sensitivity(campaign, d, ok):
    from . import design

    problem = design.salib_problem(campaign)
    x = np.column_stack([np.asarray(d[q.path], dtype=float) for q in campaign.vary])
    out = {}
    for m in FLOAT_METRICS_FOR_INDICES:
        if m not in campaign.metrics:
            continue
        y = np.asarray([v if (o and v is not None) else np.nan for v, o in zip(d[m], ok)], dtype=float)
        if np.isnan(y).any():
            # SALib's estimators need every sample; a failed run is reported, not imputed
            out[m] = {"skipped": f"{int(np.isnan(y).sum())} samples failed"}
            continue
        if campaign.design == "sobol":
            from SALib.analyze import sobol

            r = sobol.analyze(problem, y, calc_second_order=False, seed=campaign.seed)
            out[m] = {name: {"S1": float(r["S1"][i]), "S1_conf": float(r["S1_conf"][i]),
                             "ST": float(r["ST"][i]), "ST_conf": float(r["ST_conf"][i])}
                      for i, name in enumerate(problem["names"])}
        else:
            from SALib.analyze import morris

            r = morris.analyze(problem, x, y, num_levels=campaign.morris_levels, seed=campaign.seed)
            out[m] = {name: {"mu_star": float(r["mu_star"][i]), "sigma": float(r["sigma"][i]),
                             "mu_star_conf": float(r["mu_star_conf"][i])}
                      for i, name in enumerate(problem["names"])}
    return out


def write(campaign, table, out, nominal=None):
    summary = summarise(campaign, table)
    if nominal is not None:
        summary["nominal"] = nominal
    tmp = out / ".summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    tmp.replace(out / "summary.json")
    _plots(campaign, table, summary, out)
    return summary


def _plots(campaign, table, summary, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = table.to_pydict()
    ok = [s == "ok" for s in d["status"]]
    floats = [m for m in campaign.metrics if m not in ("stalled", "stall_alarm", "immobilised_at_s")]
    if floats:
        cols = min(3, len(floats))
        rows = math.ceil(len(floats) / cols)
        fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3 * rows), squeeze=False)
        for ax, m in zip(axes.flat, floats):
            v = [x for x, o in zip(d[m], ok) if o and x is not None]
            ax.hist(v, bins=30)
            ax.set_title(m, fontsize=9)
        for ax in list(axes.flat)[len(floats):]:
            ax.axis("off")
        fig.suptitle(f"{campaign.name}: {sum(ok)} finished of {len(ok)}")
        fig.tight_layout()
        fig.savefig(out / "distributions.png", dpi=90)
        plt.close(fig)
    fig, axes = plt.subplots(1, len(campaign.vary), figsize=(4 * len(campaign.vary), 3), squeeze=False)
    for ax, q in zip(axes.flat, campaign.vary):
        rows = summary["versus"][q.path]
        mid = [(r["from"] + r["to"]) / 2 for r in rows]
        for key, label in (("probability_immobilised", "immobilised"), ("probability_stalled", "stalled")):
            ax.plot(mid, [r[key] if r[key] is not None else np.nan for r in rows], "o-", label=label)
        ax.set_xlabel(q.path, fontsize=9)
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=8)
    fig.suptitle("probability per quintile of each quantity")
    fig.tight_layout()
    fig.savefig(out / "probabilities.png", dpi=90)
    plt.close(fig)
    sens = summary.get("sensitivity", {})
    usable = {m: v for m, v in sens.items() if "skipped" not in v}
    if usable:
        fig, axes = plt.subplots(1, len(usable), figsize=(4 * len(usable), 3), squeeze=False)
        for ax, (m, per) in zip(axes.flat, usable.items()):
            names = list(per)
            keys = ("S1", "ST") if campaign.design == "sobol" else ("mu_star", "sigma")
            x = np.arange(len(names))
            for j, k in enumerate(keys):
                ax.bar(x + 0.4 * j - 0.2, [per[n][k] for n in names], width=0.4, label=k)
            ax.set_xticks(x, names, rotation=30, ha="right", fontsize=7)
            ax.set_title(m, fontsize=9)
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / "sensitivity.png", dpi=90)
        plt.close(fig)
