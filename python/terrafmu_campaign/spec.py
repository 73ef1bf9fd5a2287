"""The campaign file (TOML): read, validated, with every error naming the file and the key."""

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

DISTRIBUTIONS = {
    "uniform": ("low", "high"),
    "normal": ("mean", "sd"),
    "lognormal": ("median", "sigma"),
    "truncnormal": ("mean", "sd", "low", "high"),
}
DESIGNS = ("monte_carlo", "sobol", "morris")
ENGINES = ("fmu", "direct")
# The numeric fields of `terrafmu run --json`'s summary a campaign can keep.
METRICS = (
    "distance_m",
    "final_speed_m_per_s",
    "motor_energy_j",
    "max_slip",
    "slip_error_mean",
    "slip_error_max",
    "slip_setpoint",
    "high_sinkage_entries",
    "stalled",
    "stall_alarm",
    "immobilised_at_s",
)


class CampaignError(ValueError):
    pass


@dataclass
class Quantity:
    path: str
    dist: str
    params: dict

    def bounds(self):
        """The interval a sensitivity design samples."""
        p = self.params
        if self.dist == "uniform":
            return p["low"], p["high"]
        if self.dist == "truncnormal":
            return p["low"], p["high"]
        raise CampaignError(f"vary {self.path}: sobol and morris designs need uniform or truncnormal")


@dataclass
class Campaign:
    name: str
    file: Path
    scenario: Path
    engine: str
    step: float | None
    seed: int
    design: str
    samples: int
    chunk_size: int
    out: Path
    metrics: list
    vary: list = field(default_factory=list)
    morris_levels: int = 4

    @property
    def chunks(self):
        return math.ceil(self.samples_total / self.chunk_size)

    @property
    def samples_total(self):
        d = len(self.vary)
        if self.design == "sobol":
            return self.samples * (d + 2)
        if self.design == "morris":
            return self.samples * (d + 1)
        return self.samples


def _number(where, value, *, positive=False, integer=False):
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if integer:
        ok = ok and float(value).is_integer()
    if not ok or (positive and value <= 0):
        kind = "a whole number" if integer else "a finite number"
        raise CampaignError(f"{where} = {value!r}: must be {kind}{' > 0' if positive else ''}")
    return int(value) if integer else float(value)


def load(path) -> Campaign:
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except OSError as e:
        raise CampaignError(f"{path}: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise CampaignError(f"{path}: {e}") from None
    try:
        return _parse(raw, path)
    except CampaignError as e:
        raise CampaignError(f"{path}: {e}") from None


def _parse(raw, path):
    known = {"name", "scenario", "engine", "step", "seed", "samples", "chunk_size", "out",
             "metrics", "design", "vary", "morris_levels"}
    unknown = sorted(set(raw) - known)
    if unknown:
        raise CampaignError(f"unknown keys {unknown} (known: {sorted(known)})")
    for key in ("name", "scenario", "samples", "vary"):
        if key not in raw:
            raise CampaignError(f"missing key {key!r}")
    name = raw["name"]
    if not isinstance(name, str) or not name:
        raise CampaignError("name must be a non-empty string")
    scenario = (path.parent / raw["scenario"]).resolve()
    if not scenario.is_file():
        raise CampaignError(f"scenario {raw['scenario']!r}: no such file ({scenario})")
    engine = raw.get("engine", "fmu")
    if engine not in ENGINES:
        raise CampaignError(f"engine = {engine!r}: one of {ENGINES}")
    step = raw.get("step")
    if step is not None:
        step = _number("step", step, positive=True)
    design = raw.get("design", "monte_carlo")
    if design not in DESIGNS:
        raise CampaignError(f"design = {design!r}: one of {DESIGNS}")
    samples = _number("samples", raw["samples"], positive=True, integer=True)
    chunk_size = _number("chunk_size", raw.get("chunk_size", 10), positive=True, integer=True)
    seed = _number("seed", raw.get("seed", 1), integer=True)
    if seed < 0:
        raise CampaignError(f"seed = {seed}: must be >= 0")
    metrics = raw.get("metrics", list(METRICS))
    if not isinstance(metrics, list) or not metrics:
        raise CampaignError("metrics must be a non-empty list")
    for m in metrics:
        if m not in METRICS:
            raise CampaignError(f"metric {m!r}: one of {METRICS}")
    out = Path(raw.get("out", f"out/campaigns/{name}"))
    vary = []
    if not isinstance(raw["vary"], list) or not raw["vary"]:
        raise CampaignError("vary must be a non-empty array of tables ([[vary]])")
    seen = set()
    for i, v in enumerate(raw["vary"]):
        where = f"vary[{i}]"
        if not isinstance(v, dict) or "path" not in v or "dist" not in v:
            raise CampaignError(f"{where}: needs path and dist")
        p, dist = v["path"], v["dist"]
        if p in seen:
            raise CampaignError(f"{where}: path {p!r} twice")
        seen.add(p)
        if dist not in DISTRIBUTIONS:
            raise CampaignError(f"{where} ({p}): dist = {dist!r}: one of {sorted(DISTRIBUTIONS)}")
        names = DISTRIBUTIONS[dist]
        extra = sorted(set(v) - {"path", "dist", *names})
        if extra:
            raise CampaignError(f"{where} ({p}): unknown keys {extra} for {dist} (needs {names})")
        params = {}
        for n in names:
            if n not in v:
                raise CampaignError(f"{where} ({p}): {dist} needs {n}")
            params[n] = _number(f"{where}.{n}", v[n])
        if dist in ("uniform", "truncnormal") and not params["low"] < params["high"]:
            raise CampaignError(f"{where} ({p}): low must be < high")
        if dist == "normal" and params["sd"] <= 0 or dist == "truncnormal" and params["sd"] <= 0:
            raise CampaignError(f"{where} ({p}): sd must be > 0")
        if dist == "lognormal" and (params["median"] <= 0 or params["sigma"] <= 0):
            raise CampaignError(f"{where} ({p}): median and sigma must be > 0")
        vary.append(Quantity(p, dist, params))
    c = Campaign(name=name, file=path, scenario=scenario, engine=engine, step=step, seed=seed,
                 design=design, samples=samples, chunk_size=chunk_size, out=out,
                 metrics=list(metrics), vary=vary,
                 morris_levels=_number("morris_levels", raw.get("morris_levels", 4),
                                       positive=True, integer=True))
    if design != "monte_carlo":
        for q in vary:
            q.bounds()
        if design == "sobol" and samples & (samples - 1):
            raise CampaignError(f"samples = {samples}: a sobol design needs a power of 2")
    return c
