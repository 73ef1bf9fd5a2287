"""The samples of a campaign: a table of values, one row per sample index.

Monte Carlo: sample i's values come from a generator seeded with (seed, i) alone, so a sample
is the same whoever runs it, in whatever order, with however many workers. Sobol (Saltelli's
scheme, first-order and total indices) and Morris designs come from SALib, seeded; they
sample each quantity uniformly over [low, high]."""

import numpy as np
from scipy.special import ndtr, ndtri


def salib_problem(campaign):
    return {
        "num_vars": len(campaign.vary),
        "names": [q.path for q in campaign.vary],
        "bounds": [list(q.bounds()) for q in campaign.vary],
    }


def draw(q, rng):
    p = q.params
    if q.dist == "uniform":
        return p["low"] + (p["high"] - p["low"]) * rng.random()
    if q.dist == "normal":
        return p["mean"] + p["sd"] * rng.standard_normal()
    if q.dist == "lognormal":
        return p["median"] * float(np.exp(p["sigma"] * rng.standard_normal()))
    if q.dist == "truncnormal":
        # inverse CDF between the bounds: one uniform per value, no rejection loop
        a = ndtr((p["low"] - p["mean"]) / p["sd"])
        b = ndtr((p["high"] - p["mean"]) / p["sd"])
        x = p["mean"] + p["sd"] * float(ndtri(a + (b - a) * rng.random()))
        return min(max(x, p["low"]), p["high"])
    raise ValueError(q.dist)


def monte_carlo_row(campaign, index):
    rng = np.random.default_rng([campaign.seed, index])
    return [float(draw(q, rng)) for q in campaign.vary]


def samples(campaign):
    """(n_samples, n_quantities) array of values."""
    if campaign.design == "monte_carlo":
        return np.array([monte_carlo_row(campaign, i) for i in range(campaign.samples)])
    problem = salib_problem(campaign)
    if campaign.design == "sobol":
        from SALib.sample import sobol

        return sobol.sample(problem, campaign.samples, calc_second_order=False,
                            seed=campaign.seed)
    from SALib.sample import morris

    return morris.sample(problem, campaign.samples, num_levels=campaign.morris_levels,
                         seed=campaign.seed)
