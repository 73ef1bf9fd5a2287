//! Survival: the next population from the pool of survivors and offspring.

use super::crowding::{crowding_from_orders, prune_from_orders, ObjectiveOrders, PruneWorkspace};
use super::quotas::fill_front_quotas;
use super::sort::{total_order_key, SortWorkspace};
use super::{Individual, Survival};
use std::cmp::Reverse;

/// Survival's buffers, reused from one generation to the next (without them a generation
/// made ≈ 30 allocations, most too large for the allocator's per-thread cache).
#[derive(Debug, Default)]
pub(super) struct Workspace {
    sort: SortWorkspace,
    orders: ObjectiveOrders,
    prune: PruneWorkspace,
    keep: Vec<usize>,
    /// (member, rank, crowding) of the kept
    assigned: Vec<(usize, usize, f64)>,
    /// per pool member its index among the survivors, `usize::MAX` if discarded
    new_position: Vec<usize>,
    /// one-shot cut: positions in the front by decreasing crowding
    by_crowding: Vec<usize>,
    /// controlled elitism: the feasible fronts' sizes and their quotas
    pub(super) front_sizes: Vec<usize>,
    quotas: Vec<usize>,
}

/// A member without buffers, left in a pool slot whose member moved on.
fn vacated() -> Individual {
    Individual {
        x: Vec::new(),
        f: Vec::new(),
        violation: 0.0,
        rank: usize::MAX,
        crowding: 0.0,
    }
}

/// Keep the best `n` of `pool` by (front, crowding): whole fronts while they fit, then the
/// first front that does not is cut by `survival`. With a `fraction` (controlled elitism),
/// each feasible front is cut by `survival` to its quota ([`front_quotas`](super::front_quotas) over the
/// feasible fronts), and infeasible fronts fill what room is left as without. The kept go
/// to `out` (cleared first) ranked and crowded, in front order (the caller orders the final
/// population); the others to `spare`; `pool` is left empty.
pub(super) fn survive(
    pool: &mut Vec<Individual>,
    n: usize,
    (survival, fraction): (Survival, Option<f64>),
    spare: &mut Vec<Individual>,
    ws: &mut Workspace,
    out: &mut Vec<Individual>,
) {
    ws.sort.sort(pool);
    let fronts = &ws.sort.fronts;
    let keep = &mut ws.keep;
    keep.clear();
    let assigned = &mut ws.assigned;
    assigned.clear();
    let objs: Vec<&[f64]> = pool.iter().map(|p| p.f.as_slice()).collect();
    ws.front_sizes.clear();
    ws.front_sizes.extend(
        fronts
            .iter()
            .take_while(|front| pool[front[0]].feasible())
            .map(Vec::len),
    );
    ws.quotas.clear();
    if let Some(f) = fraction {
        // Infeasible members (a refused design among them) are no better for being on a
        // front of their own, so quotas share out the feasible fronts only.
        fill_front_quotas(&ws.front_sizes, n, f, &mut ws.quotas);
    }
    for (r, front) in fronts.iter().enumerate() {
        let room = match ws.quotas.get(r) {
            Some(&quota) => quota,
            None => n - keep.len(),
        };
        if room == 0 {
            continue;
        }
        // A front is all feasible or all infeasible (feasible members dominate every
        // infeasible one); a feasible front is mutually non-dominated.
        let feasible = pool[front[0]].feasible();
        ws.orders.sort(&objs, front, true, feasible);
        let pr = &mut ws.prune;
        if front.len() <= room {
            crowding_from_orders(
                &objs,
                front,
                &ws.orders,
                &mut pr.kept_distance,
                &mut pr.sorted,
            );
            for (&i, &di) in front.iter().zip(&pr.kept_distance) {
                assigned.push((i, r, di));
                keep.push(i);
            }
        } else {
            match survival {
                Survival::IterativeCrowding => {
                    prune_from_orders(&objs, front, &ws.orders, room, pr);
                }
                Survival::Crowding => {
                    crowding_from_orders(&objs, front, &ws.orders, &mut pr.initial, &mut pr.sorted);
                    let d = &pr.initial;
                    let pos = &mut ws.by_crowding;
                    pos.clear();
                    pos.extend(0..front.len());
                    pos.sort_unstable_by_key(|&w| (Reverse(total_order_key(d[w])), w));
                    pos.truncate(room);
                    pr.kept.clear();
                    pr.kept.extend_from_slice(pos);
                    pr.kept_distance.clear();
                    pr.kept_distance.extend(pos.iter().map(|&w| d[w]));
                }
            }
            for (&w, &di) in pr.kept.iter().zip(&pr.kept_distance) {
                assigned.push((front[w], r, di));
                keep.push(front[w]);
            }
        }
        if keep.len() == n {
            break;
        }
    }
    for &(i, r, d) in assigned.iter() {
        pool[i].rank = r;
        pool[i].crowding = d;
    }
    let new_position = &mut ws.new_position;
    new_position.clear();
    new_position.resize(pool.len(), usize::MAX);
    for (j, &i) in keep.iter().enumerate() {
        new_position[i] = j;
    }
    out.clear();
    out.extend(
        keep.iter()
            .map(|&i| std::mem::replace(&mut pool[i], vacated())),
    );
    spare.extend(
        pool.drain(..)
            .zip(new_position.iter())
            .filter(|&(_, &j)| j == usize::MAX)
            .map(|(p, _)| p),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::offline::nsga2::crowding::prune_by_crowding;
    use crate::offline::nsga2::tests::ind;
    use crate::offline::rng::Rng;

    #[test]
    fn a_reused_workspace_gives_what_a_fresh_one_gives() {
        // Coarse grid values: many equal and duplicate objective vectors, some infeasible
        // members; one workspace for every call, holding buffers left by other sizes and
        // objective counts.
        let mut rng = Rng::new(7);
        let member = |rng: &mut Rng, m: usize| {
            let f: Vec<f64> = (0..m).map(|_| (rng.uniform() * 4.0).floor()).collect();
            let v = if rng.uniform() < 0.2 {
                (rng.uniform() * 2.0).floor()
            } else {
                0.0
            };
            ind(&f, v)
        };
        let mut ws = Workspace::default();
        for m in 1..=3 {
            for trial in 0..60 {
                let n = 4 + trial % 9;
                let mut pop: Vec<Individual> = (0..2 * n).map(|_| member(&mut rng, m)).collect();
                let survival = if trial % 2 == 0 {
                    Survival::IterativeCrowding
                } else {
                    Survival::Crowding
                };
                for _ in 0..3 {
                    let fresh = survive_once(&pop, n, survival, None);
                    let (mut spare, mut survivors) = (Vec::new(), Vec::new());
                    survive(
                        &mut pop,
                        n,
                        (survival, None),
                        &mut spare,
                        &mut ws,
                        &mut survivors,
                    );
                    assert_eq!(survivors, fresh, "m = {m}, trial {trial}");
                    pop = survivors;
                    pop.extend((0..n).map(|_| member(&mut rng, m)));
                }
            }
        }
    }

    /// A pool of two-objective fronts of the given sizes: front i is (t + i, 1 − t + i) over
    /// distinct t in [0, 1], so each member of front i dominates every member of front i + 1.
    /// `x[0]` numbers the members.
    fn layered_pool(sizes: &[usize]) -> Vec<Individual> {
        let mut pool = Vec::new();
        for (i, &size) in sizes.iter().enumerate() {
            for j in 0..size {
                // an irrational step: no two fronts share a t, no equal values
                let t = ((j as f64 + 0.5) * 0.618_033_988_749_895).fract();
                let mut m = ind(&[t + i as f64, 1.0 - t + i as f64], 0.0);
                m.x = vec![pool.len() as f64];
                pool.push(m);
            }
        }
        pool
    }

    /// The kept rank-0 members of `out` (members of `pool` labelled by x[0]) are what
    /// iterative pruning keeps of `pool[..size]` (the first front) down to `keep`.
    fn assert_first_front_is_prunings(
        pool: &[Individual],
        out: &[Individual],
        size: usize,
        keep: usize,
    ) {
        let mut front1: Vec<usize> = (0..size).collect();
        front1.sort_by(|&a, &b| pool[a].f[0].total_cmp(&pool[b].f[0]));
        let objs: Vec<&[f64]> = pool.iter().map(|p| p.f.as_slice()).collect();
        let (kept, _) = prune_by_crowding(&objs, &front1, keep);
        let mut expected: Vec<usize> = kept.iter().map(|&w| front1[w]).collect();
        expected.sort_unstable();
        let mut got: Vec<usize> = out
            .iter()
            .filter(|p| p.rank == 0)
            .map(|p| p.x[0] as usize)
            .collect();
        got.sort_unstable();
        assert_eq!(got, expected);
    }

    fn survive_once(
        pool: &[Individual],
        n: usize,
        survival: Survival,
        fraction: Option<f64>,
    ) -> Vec<Individual> {
        let (mut spare, mut out) = (Vec::new(), Vec::new());
        survive(
            &mut pool.to_vec(),
            n,
            (survival, fraction),
            &mut spare,
            &mut Workspace::default(),
            &mut out,
        );
        out
    }

    fn rank_counts(pop: &[Individual]) -> Vec<usize> {
        let mut c = vec![0; pop.iter().map(|p| p.rank + 1).max().unwrap_or(0)];
        for p in pop {
            c[p.rank] += 1;
        }
        c
    }

    #[test]
    fn survival_with_a_fraction_keeps_the_quotas() {
        for survival in [Survival::IterativeCrowding, Survival::Crowding] {
            // higher fronts with enough members: front 1 cut to 55, every front at most
            // its quota (55, 29, 16)
            let pool = layered_pool(&[120, 50, 30]);
            let out = survive_once(&pool, 100, survival, Some(0.55));
            assert_eq!(rank_counts(&out), vec![55, 29, 16], "{survival:?}");
            // too few members of higher ranks: front 1 gets what they cannot take
            let pool = layered_pool(&[170, 20, 10]);
            let out = survive_once(&pool, 100, survival, Some(0.55));
            assert_eq!(rank_counts(&out), vec![70, 20, 10], "{survival:?}");
            // standard NSGA-II would keep 100 of front 1
            assert_eq!(
                rank_counts(&survive_once(&pool, 100, survival, None)),
                vec![100]
            );
        }
        // The cut of a front over its quota is the configured survival's: front 1's kept
        // members are exactly what iterative pruning keeps of that front.
        let pool = layered_pool(&[120, 50, 30]);
        let out = survive_once(&pool, 100, Survival::IterativeCrowding, Some(0.55));
        assert_first_front_is_prunings(&pool, &out, 120, 55);
    }

    #[test]
    fn survival_with_a_fraction_keeps_the_quotas_with_three_objectives() {
        // Layers of points on the planes f1 + f2 + f3 = 1 + 3i (mutually non-dominated in a
        // layer, every point of layer i + 1 dominated by layer i): the three-objective path,
        // whose fronts take their f2 order from the pool's.
        let mut pool = Vec::new();
        for (i, &size) in [120, 50, 30].iter().enumerate() {
            for j in 0..size {
                let (mut a, mut b) = (
                    ((j as f64 + 0.5) * 0.618_033_988_749_895).fract(),
                    ((j as f64 + 0.5) * 0.414_213_562_373_095).fract(),
                );
                if a + b > 1.0 {
                    (a, b) = (1.0 - a, 1.0 - b);
                }
                let o = i as f64;
                let mut m = ind(&[a + o, b + o, 1.0 - a - b + o], 0.0);
                m.x = vec![pool.len() as f64];
                pool.push(m);
            }
        }
        for survival in [Survival::IterativeCrowding, Survival::Crowding] {
            let out = survive_once(&pool, 100, survival, Some(0.55));
            assert_eq!(rank_counts(&out), vec![55, 29, 16], "{survival:?}");
        }
        let out = survive_once(&pool, 100, Survival::IterativeCrowding, Some(0.55));
        assert_first_front_is_prunings(&pool, &out, 120, 55);
    }

    #[test]
    fn survival_with_a_fraction_leaves_infeasible_fronts_to_the_leftover_room() {
        // 150 feasible on one front and 50 infeasible (two violation levels): quotas share
        // out the feasible fronts only (K = 1: all 100 slots), no infeasible member is kept
        let mut pool = layered_pool(&[150]);
        for j in 0..50 {
            let mut m = ind(&[0.0, 0.0], 1.0 + (j % 2) as f64);
            m.x = vec![(150 + j) as f64];
            pool.push(m);
        }
        let out = survive_once(&pool, 100, Survival::IterativeCrowding, Some(0.55));
        assert!(out.iter().all(|p| p.feasible()));
        assert_eq!(rank_counts(&out), vec![100]);
        // 60 + 20 feasible: all kept, the 20 slots left to the infeasible fronts by rank
        let mut pool = layered_pool(&[60, 20]);
        for j in 0..50 {
            let mut m = ind(&[0.0, 0.0], 1.0 + (j % 2) as f64);
            m.x = vec![(80 + j) as f64];
            pool.push(m);
        }
        let out = survive_once(&pool, 100, Survival::IterativeCrowding, Some(0.55));
        assert_eq!(rank_counts(&out), vec![60, 20, 20]);
        assert!(out
            .iter()
            .filter(|p| !p.feasible())
            .all(|p| p.violation == 1.0));
    }
}
