//! Crowding distance (one-shot) and iterative crowding pruning of a front.

use super::sort::{non_dominated_sort, packed_positions, total_order_key, PACKED_MAX};
use super::Individual;
use std::cmp::Reverse;
use std::collections::binary_heap::{BinaryHeap, PeekMut};

/// Crowding distance of the members `front` of `objectives` (Deb et al. 2002): per
/// objective, sort, give the extremes +∞ and every interior point the normalised gap
/// (f[k+1] − f[k−1]) / (f_max − f_min) between its neighbours; sum over objectives.
/// An objective with zero range adds nothing. Returns distances in the order of `front`.
pub fn crowding_distance(objectives: &[&[f64]], front: &[usize]) -> Vec<f64> {
    let mut orders = ObjectiveOrders::default();
    orders.sort(objectives, front, false, false);
    let (mut dist, mut sorted) = (Vec::new(), Vec::new());
    crowding_from_orders(objectives, front, &orders, &mut dist, &mut sorted);
    dist
}

/// Assign rank and crowding distance to every member of `pop`; returns the fronts.
pub fn rank_and_crowd(pop: &mut [Individual]) -> Vec<Vec<usize>> {
    let fronts = non_dominated_sort(pop);
    let mut dists = Vec::with_capacity(fronts.len());
    {
        let objs: Vec<&[f64]> = pop.iter().map(|p| p.f.as_slice()).collect();
        for front in &fronts {
            dists.push(crowding_distance(&objs, front));
        }
    }
    for (r, (front, d)) in fronts.iter().zip(dists).enumerate() {
        for (&i, di) in front.iter().zip(d) {
            pop[i].rank = r;
            pop[i].crowding = di;
        }
    }
    fronts
}

/// Per objective k, the positions (in `front`) in increasing order of f_k, ties by
/// position; flattened, objective k at `k·n..(k+1)·n`. Its buffers are reused from one sort
/// to the next.
#[derive(Debug, Default)]
pub(super) struct ObjectiveOrders {
    n: usize,
    m: usize,
    pos: Vec<u32>,
    keyed: Vec<(i64, u32)>,
    words: Vec<u64>,
}

impl ObjectiveOrders {
    /// `in_f1_order`: `front` is already in increasing f₁ (a front of the non-dominated sort
    /// is: it comes in the sort's (violation, f₁, …) order and a front's members share one
    /// violation), so f₁'s order is the identity and needs no sort.
    /// `mutual_front`: its members are feasible and mutually non-dominated, so that with two
    /// objectives f₂'s order is f₁'s reversed (equal f₁ forces equal f₂ in such a front,
    /// and a larger f₁ a smaller f₂). The reversal, not a sort by f₂, because it orders
    /// duplicates the other way round, which their crowding distances depend on.
    pub(super) fn sort(
        &mut self,
        objectives: &[&[f64]],
        front: &[usize],
        in_f1_order: bool,
        mutual_front: bool,
    ) {
        let n = front.len();
        let m = front.first().map_or(0, |&i| objectives[i].len());
        self.n = n;
        self.m = m;
        let pos = &mut self.pos;
        pos.clear();
        for k in 0..m {
            if k == 0 && in_f1_order {
                debug_assert!(front.windows(2).all(|p| {
                    total_order_key(objectives[p[0]][0]) <= total_order_key(objectives[p[1]][0])
                }));
                pos.extend(0..n as u32);
            } else if k == 1 && m == 2 && mutual_front {
                for w in (0..n).rev() {
                    pos.push(pos[w]);
                }
            } else if n <= PACKED_MAX {
                let value = |w: usize| total_order_key(objectives[front[w]][k]);
                let positions = packed_positions(n, value, |w| (value(w), w), &mut self.words);
                pos.extend(positions.map(|w| w as u32));
            } else {
                let keyed = &mut self.keyed;
                keyed.clear();
                keyed.extend(
                    front
                        .iter()
                        .enumerate()
                        .map(|(w, &i)| (total_order_key(objectives[i][k]), w as u32)),
                );
                keyed.sort_unstable();
                pos.extend(keyed.iter().map(|&(_, w)| w));
            }
        }
    }

    fn of(&self, k: usize) -> &[u32] {
        &self.pos[k * self.n..(k + 1) * self.n]
    }
}

/// One-shot crowding distances of `front` into `dist` (in the order of `front`); `sorted`
/// is scratch.
pub(super) fn crowding_from_orders(
    objectives: &[&[f64]],
    front: &[usize],
    orders: &ObjectiveOrders,
    dist: &mut Vec<f64>,
    sorted: &mut Vec<f64>,
) {
    let n = front.len();
    dist.clear();
    if n <= 2 {
        dist.resize(n, f64::INFINITY);
        return;
    }
    dist.resize(n, 0.0);
    for k in 0..orders.m {
        let order = orders.of(k);
        sorted.clear();
        sorted.extend(order.iter().map(|&w| objectives[front[w as usize]][k]));
        let (lo, hi) = (sorted[0], sorted[n - 1]);
        dist[order[0] as usize] = f64::INFINITY;
        dist[order[n - 1] as usize] = f64::INFINITY;
        let range = hi - lo;
        if range <= 0.0 || !range.is_finite() {
            continue;
        }
        let inv = 1.0 / range;
        for w in 1..(n - 1) {
            dist[order[w] as usize] += (sorted[w + 1] - sorted[w - 1]) * inv;
        }
    }
}

/// Iterative crowding-distance pruning (Kukkonen & Deb, "Improved pruning of non-dominated
/// solutions based on crowding distance", CEC 2006): from the members `front` of
/// `objectives`, remove the one with the smallest crowding distance, update the distances
/// of its neighbours in every objective, and repeat until `keep` remain. Each objective is
/// normalised by its range over the whole `front` (fixed during pruning); extremes have
/// +∞ and go last. Ties remove the member later in `front`. Returns the kept positions in
/// `front` (increasing) and their crowding distances among the kept members — what
/// [`crowding_distance`] of the kept set would give, except that a removed extreme leaves
/// the normalisation unchanged.
pub fn prune_by_crowding(
    objectives: &[&[f64]],
    front: &[usize],
    keep: usize,
) -> (Vec<usize>, Vec<f64>) {
    let mut orders = ObjectiveOrders::default();
    orders.sort(objectives, front, false, false);
    let mut ws = PruneWorkspace::default();
    prune_from_orders(objectives, front, &orders, keep, &mut ws);
    (ws.kept, ws.kept_distance)
}

/// The pruning's buffers, reused from one generation to the next; the result in `kept`
/// and `kept_distance`.
#[derive(Debug, Default)]
pub(super) struct PruneWorkspace {
    pub(super) initial: Vec<f64>,
    pub(super) sorted: Vec<f64>,
    heap: Vec<(Reverse<i64>, u32)>,
    removed: Vec<bool>,
    /// kept positions in `front`, increasing
    pub(super) kept: Vec<usize>,
    /// their crowding distances among the kept
    pub(super) kept_distance: Vec<f64>,
}

pub(super) fn prune_from_orders(
    objectives: &[&[f64]],
    front: &[usize],
    orders: &ObjectiveOrders,
    keep: usize,
    ws: &mut PruneWorkspace,
) {
    let n = front.len();
    ws.kept.clear();
    ws.kept_distance.clear();
    if keep >= n {
        ws.kept.extend(0..n);
        crowding_from_orders(
            objectives,
            front,
            orders,
            &mut ws.kept_distance,
            &mut ws.sorted,
        );
        return;
    }
    if keep == 0 {
        return;
    }
    let m = orders.m;
    const NONE: u32 = u32::MAX;
    // Per objective k, at k·n + w: the value of position w and its neighbours in that
    // objective's order (a doubly linked list that removals unlink).
    let mut value = vec![0.0; m * n];
    let mut prev = vec![NONE; m * n];
    let mut next = vec![NONE; m * n];
    let mut scale = vec![0.0; m];
    for k in 0..m {
        let order = orders.of(k);
        for (w, &i) in front.iter().enumerate() {
            value[k * n + w] = objectives[i][k];
        }
        for pair in order.windows(2) {
            next[k * n + pair[0] as usize] = pair[1];
            prev[k * n + pair[1] as usize] = pair[0];
        }
        let range = value[k * n + order[n - 1] as usize] - value[k * n + order[0] as usize];
        // a zero or non-finite range adds nothing, as in `crowding_distance`
        scale[k] = if range > 0.0 && range.is_finite() {
            1.0 / range
        } else {
            0.0
        };
    }
    let distance = |prev: &[u32], next: &[u32], w: usize| -> f64 {
        let mut d = 0.0;
        for k in 0..m {
            let (p, q) = (prev[k * n + w], next[k * n + w]);
            if p == NONE || q == NONE {
                return f64::INFINITY;
            }
            if scale[k] > 0.0 {
                d += (value[k * n + q as usize] - value[k * n + p as usize]) * scale[k];
            }
        }
        d
    };
    // Removal order: a min-heap on (distance, later position first), one entry per
    // remaining member, kept lazily: a removal only widens its neighbours' gaps, so
    // distances never decrease and an entry's key is at most its member's current distance;
    // a top entry whose key is current is the minimum, a stale one is refreshed in place
    // (one sift-down, not a pop and a push).
    // Its first keys are the one-shot crowding distances (the same terms summed in the same
    // order as `distance`, hence the same bits).
    crowding_from_orders(objectives, front, orders, &mut ws.initial, &mut ws.sorted);
    let mut entries = std::mem::take(&mut ws.heap);
    entries.clear();
    entries.extend(
        ws.initial
            .iter()
            .enumerate()
            .map(|(w, &d)| (Reverse(total_order_key(d)), w as u32)),
    );
    let mut heap = BinaryHeap::from(entries);
    let removed = &mut ws.removed;
    removed.clear();
    removed.resize(n, false);
    for _ in keep..n {
        let w = loop {
            let mut top = heap.peek_mut().expect("one entry per remaining member");
            let (Reverse(key), w) = *top;
            let current = total_order_key(distance(&prev, &next, w as usize));
            if current == key {
                PeekMut::pop(top);
                break w as usize;
            }
            *top = (Reverse(current), w);
        };
        removed[w] = true;
        for k in 0..m {
            let (p, q) = (prev[k * n + w], next[k * n + w]);
            if p != NONE {
                next[k * n + p as usize] = q;
            }
            if q != NONE {
                prev[k * n + q as usize] = p;
            }
        }
    }
    ws.heap = heap.into_vec();
    ws.kept.extend((0..n).filter(|&w| !removed[w]));
    ws.kept_distance
        .extend(ws.kept.iter().map(|&w| distance(&prev, &next, w)));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::offline::rng::Rng;

    #[test]
    fn crowding_distance_matches_hand_computation() {
        // Points on a line f2 = 4 − f1 at f1 = 0, 1, 3, 4: ranges 4 and 4.
        let pts: [[f64; 2]; 4] = [[0.0, 4.0], [1.0, 3.0], [3.0, 1.0], [4.0, 0.0]];
        let objs: Vec<&[f64]> = pts.iter().map(|p| p.as_slice()).collect();
        let d = crowding_distance(&objs, &[0, 1, 2, 3]);
        assert!(d[0].is_infinite() && d[3].is_infinite());
        // Point 1: neighbours at f1 = 0 and 3 → 3/4 per objective, two objectives.
        approx::assert_relative_eq!(d[1], 1.5, epsilon = 1e-15);
        approx::assert_relative_eq!(d[2], 1.5, epsilon = 1e-15);
        // A degenerate objective (zero range) adds nothing.
        let flat: [[f64; 2]; 3] = [[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]];
        let objs: Vec<&[f64]> = flat.iter().map(|p| p.as_slice()).collect();
        let d = crowding_distance(&objs, &[0, 1, 2]);
        approx::assert_relative_eq!(d[1], 1.0, epsilon = 1e-15);
    }

    /// Iterative pruning by its definition, recomputed from scratch after every removal:
    /// per objective, the remaining members in (value, position) order, the extremes +∞,
    /// interior members the neighbours' gap over the whole front's range.
    fn prune_reference(pts: &[Vec<f64>], keep: usize) -> Vec<usize> {
        let n = pts.len();
        let m = pts[0].len();
        let range: Vec<f64> = (0..m)
            .map(|k| {
                let v = pts.iter().map(|p| p[k]);
                v.clone().fold(f64::MIN, f64::max) - v.fold(f64::MAX, f64::min)
            })
            .collect();
        let mut alive: Vec<usize> = (0..n).collect();
        while alive.len() > keep {
            let mut dist = vec![0.0; n];
            for k in 0..m {
                let mut order = alive.clone();
                order.sort_by(|&a, &b| pts[a][k].total_cmp(&pts[b][k]).then(a.cmp(&b)));
                dist[order[0]] = f64::INFINITY;
                dist[*order.last().unwrap()] = f64::INFINITY;
                for w in 1..order.len() - 1 {
                    if range[k] > 0.0 {
                        dist[order[w]] += (pts[order[w + 1]][k] - pts[order[w - 1]][k]) / range[k];
                    }
                }
            }
            // smallest distance; among equals the later position
            let &victim = alive
                .iter()
                .min_by(|&&a, &&b| dist[a].total_cmp(&dist[b]).then(b.cmp(&a)))
                .unwrap();
            alive.retain(|&w| w != victim);
        }
        alive
    }

    #[test]
    fn iterative_pruning_agrees_with_its_definition() {
        let mut rng = Rng::new(31);
        for (m, n, keep, coarse) in [
            (2, 40, 17, false),
            (3, 60, 25, false),
            (2, 50, 20, true),
            (3, 45, 30, true),
            // four objectives
            (4, 40, 15, false),
            (4, 40, 22, true),
        ] {
            for _ in 0..20 {
                // Non-dominated 2-D points on a line, or arbitrary points (the pruning does not
                // need a front); coarse values make ties and duplicates.
                let pts: Vec<Vec<f64>> = (0..n)
                    .map(|_| {
                        let v = |r: &mut Rng| {
                            let u = r.uniform();
                            if coarse {
                                (u * 8.0).floor()
                            } else {
                                u
                            }
                        };
                        if m == 2 && !coarse {
                            let a = v(&mut rng);
                            vec![a, 1.0 - a]
                        } else {
                            (0..m).map(|_| v(&mut rng)).collect()
                        }
                    })
                    .collect();
                let objs: Vec<&[f64]> = pts.iter().map(|p| p.as_slice()).collect();
                let front: Vec<usize> = (0..n).collect();
                let (kept, d) = prune_by_crowding(&objs, &front, keep);
                assert_eq!(kept, prune_reference(&pts, keep), "m {m} coarse {coarse}");
                assert_eq!(d.len(), keep);
                assert!(d.iter().all(|x| *x >= 0.0));
            }
        }
    }

    #[test]
    fn iterative_pruning_closes_gaps_that_one_shot_crowding_leaves() {
        // f1 = 0, 1, 1.05, 2.1, 3 on f2 = 3 − f1, keep 3. One-shot crowding distances are
        // 1.05·(2/3), 1.1·(2/3), 1.95·(2/3) for the interior: it keeps 2.1 and leaves the gap
        // 0 → 2.1. Iteratively, 1 goes first; then 1.05's gap is 2.1 and 2.1's 1.95, so 2.1
        // goes: 0, 1.05, 3 (largest gap 1.95).
        let pts: Vec<Vec<f64>> = [0.0, 1.0, 1.05, 2.1, 3.0]
            .iter()
            .map(|&a| vec![a, 3.0 - a])
            .collect();
        let objs: Vec<&[f64]> = pts.iter().map(|p| p.as_slice()).collect();
        let front = [0, 1, 2, 3, 4];
        let (kept, d) = prune_by_crowding(&objs, &front, 3);
        assert_eq!(kept, vec![0, 2, 4]);
        assert!(d[0].is_infinite() && d[2].is_infinite());
        approx::assert_relative_eq!(d[1], 2.0 * 3.0 / 3.0, epsilon = 1e-12);
        let classic = crowding_distance(&objs, &front);
        let mut order: Vec<usize> = (0..5).collect();
        order.sort_by(|&a, &b| classic[b].total_cmp(&classic[a]));
        assert_eq!(order[..3].iter().filter(|&&w| w == 3).count(), 1);
        // keep ≥ size: everything, with the one-shot distances
        let (all, d_all) = prune_by_crowding(&objs, &front, 9);
        assert_eq!(all, vec![0, 1, 2, 3, 4]);
        assert_eq!(d_all, classic);
    }
}
