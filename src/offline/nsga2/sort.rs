//! Non-dominated sorting: the pool's fronts under Deb's constrained domination, each in the
//! sort's lexicographic order.

use super::Individual;
use std::cmp::Ordering;

/// Pareto dominance for minimisation: a ≤ b everywhere and a < b somewhere.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut strictly = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        if x < y {
            strictly = true;
        }
    }
    strictly
}

/// Deb's constrained domination: feasible beats infeasible, lower violation beats higher,
/// and among feasible points plain Pareto dominance decides.
pub fn constrained_dominates(a: &Individual, b: &Individual) -> bool {
    match (a.feasible(), b.feasible()) {
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.violation < b.violation,
        (true, true) => dominates(&a.f, &b.f),
    }
}

/// An integer whose order is `f64::total_cmp`'s (the same bit transform) except that −0.0
/// counts as +0.0, so that keys sort as plain integers. The zeros must be one value: they are
/// equal as numbers, hence in dominance, and the non-dominated sort relies on no member
/// being dominated by a later one in the lexicographic order, which a (+0, 1) placed after
/// a (−0, 2) would break (test `three_objective_sort_is_exact_with_ties_duplicates_and_signed_zeros`).
pub(super) fn total_order_key(v: f64) -> i64 {
    let b = (v + 0.0).to_bits() as i64;
    b ^ ((((b >> 63) as u64) >> 1) as i64)
}

/// The largest set [`packed_positions`] sorts: a position fits in a word's low 8 bits.
pub(super) const PACKED_MAX: usize = 256;

/// The positions 0..n (n ≤ [`PACKED_MAX`]) in increasing order of `key(w)`, where `lead(w)`
/// is `key(w)`'s first component (so where leads differ, their order is the keys') and the
/// keys are distinct (they end in w). One word per position is sorted, the lead's top 56
/// bits then w, instead of the key tuples: one-word compares and moves, the sorts of the
/// pool and of the fronts' objectives in every generation (docs/offline.md, "NSGA-II: the
/// kept optimisations"). Runs of words equal in the lead's bits (equal values, mostly) are
/// then re-sorted by their keys, which gives exactly the keys' order.
pub(super) fn packed_positions<'w, K: Ord>(
    n: usize,
    lead: impl Fn(usize) -> i64,
    key: impl Fn(usize) -> K,
    words: &'w mut Vec<u64>,
) -> impl Iterator<Item = usize> + 'w {
    assert!(n <= PACKED_MAX);
    const LOW: u64 = 0xff;
    // the sign bit flipped: i64 order as u64 order
    let high = |w: usize| ((lead(w) as u64) ^ (1 << 63)) & !LOW;
    words.clear();
    words.extend((0..n).map(|w| high(w) | w as u64));
    words.sort_unstable();
    let mut start = 0;
    while start < n {
        let h = words[start] & !LOW;
        let end = start
            + 1
            + words[start + 1..]
                .iter()
                .take_while(|&&v| v & !LOW == h)
                .count();
        if end - start > 1 {
            words[start..end].sort_unstable_by_key(|&v| key((v & LOW) as usize));
        }
        start = end;
    }
    words.iter().map(|&v| (v & LOW) as usize)
}

/// Non-dominated sorting under constrained domination: the fronts as lists of indices, each
/// in increasing index order.
///
/// Efficient non-dominated sort with sequential search (ENS-SS, Zhang, Tian, Cheng & Jin,
/// IEEE TEC 19(2), 2015) instead of Deb's O(M·N²) "fast" sort: members are visited in
/// (violation, f₁, f₂, …) lexicographic order, in which no member can be dominated by a later
/// one, so each member is only checked, one way, against the fronts built so far, stopping
/// at the first front with no dominator. Same fronts as Deb's procedure (a test checks the
/// rank definition directly), several times fewer dominance checks on NSGA-II populations.
pub fn non_dominated_sort(pop: &[Individual]) -> Vec<Vec<usize>> {
    let mut ws = SortWorkspace::default();
    ws.sort(pop);
    for front in &mut ws.fronts {
        front.sort_unstable();
    }
    ws.fronts
}

/// (violation, f₁, f₂, f₃, index) as integers ordered like `total_cmp`: with up to three
/// objectives the tuple order is the whole lexicographic order (missing objectives are 0).
/// Keys made once and sorted as plain tuples, not compared through the members' objective
/// vectors (docs/offline.md, "NSGA-II: the kept optimisations").
type SortKey = (i64, i64, i64, i64, usize);

fn sort_key(p: &Individual, i: usize) -> SortKey {
    let f = |k: usize| p.f.get(k).map_or(0, |&v| total_order_key(v));
    (total_order_key(p.violation), f(0), f(1), f(2), i)
}

/// The non-dominated sort's buffers, reused from one generation to the next.
#[derive(Debug, Default)]
pub(super) struct SortWorkspace {
    /// the members' keys, sorted
    keyed: Vec<SortKey>,
    /// scratch of [`packed_positions`]
    words: Vec<u64>,
    /// pool indices in sort order
    order: Vec<usize>,
    /// two objectives: per front, its last member's (f1, f2)
    last_rows: Vec<[f64; 2]>,
    /// three objectives: per front (the first ones; the rest are left from earlier sorts),
    /// its staircase
    stairs: Vec<Vec<(f64, f64, f64)>>,
    /// the result: fronts of pool indices, each in sort order
    pub(super) fronts: Vec<Vec<usize>>,
}

impl SortWorkspace {
    /// The fronts of [`non_dominated_sort`] into `self.fronts`, each in the sort's
    /// (violation, f₁, f₂, …, index) order (the crowding breaks ties by position in the
    /// front, so this order is part of the result); the order itself (pool indices) into
    /// `self.order`.
    pub(super) fn sort(&mut self, pop: &[Individual]) {
        self.order.clear();
        let up_to_three = pop.iter().all(|p| p.f.len() <= 3);
        let violation = pop.first().map(|p| p.violation.to_bits());
        if pop.len() <= PACKED_MAX
            && up_to_three
            && pop.iter().all(|p| Some(p.violation.to_bits()) == violation)
        {
            // one violation (all feasible, usually): f₁ leads the keys
            let f1 = |i: usize| sort_key(&pop[i], i).1;
            let positions =
                packed_positions(pop.len(), f1, |i| sort_key(&pop[i], i), &mut self.words);
            self.order.extend(positions);
        } else {
            self.order_by_keys(pop, up_to_three);
        }
        self.place(pop);
    }

    /// `self.order` from the key tuples, for any pool.
    fn order_by_keys(&mut self, pop: &[Individual], up_to_three: bool) {
        let keyed = &mut self.keyed;
        keyed.clear();
        keyed.extend(pop.iter().enumerate().map(|(i, p)| sort_key(p, i)));
        if up_to_three {
            keyed.sort_unstable();
        } else {
            // f4, … compared only on ties of the first three
            keyed.sort_unstable_by(|x, y| {
                (x.0, x.1, x.2, x.3)
                    .cmp(&(y.0, y.1, y.2, y.3))
                    .then_with(|| {
                        let (pa, pb) = (&pop[x.4], &pop[y.4]);
                        pa.f.iter()
                            .zip(&pb.f)
                            .skip(3)
                            .map(|(a, b)| total_order_key(*a).cmp(&total_order_key(*b)))
                            .find(|o| o.is_ne())
                            .unwrap_or(Ordering::Equal)
                    })
                    .then(x.4.cmp(&y.4))
            });
        }
        self.order.extend(keyed.iter().map(|k| k.4));
    }

    /// The fronts of the members in `self.order`.
    fn place(&mut self, pop: &[Individual]) {
        let order = &self.order;
        let fronts = &mut self.fronts;
        fronts.clear();
        let m = pop.first().map_or(0, |p| p.f.len());
        // A new front k, when p is in none of the first k.
        let join = |fronts: &mut Vec<Vec<usize>>, k: usize, i: usize| {
            if k == fronts.len() {
                fronts.push(Vec::new());
            }
            fronts[k].push(i);
        };
        // All feasible (the usual case): a member q before p in the sort order has
        // q.f1 ≤ p.f1, so q dominates p exactly when q.f_k ≤ p.f_k for k ≥ 2 and q ≠ p.
        let feasible = pop.iter().all(|p| p.feasible() && p.f.len() == m);
        if feasible && m == 2 {
            // Two objectives: the front's last member has its smallest f2, so it alone decides
            // whether the front holds a dominator (Jensen 2003): q (before p in the sort
            // order, so q.f1 ≤ p.f1) dominates p iff q.f2 ≤ p.f2 and q ≠ p. The fronts' last
            // members' rows are kept side by side. (Bisection over the fronts is valid too,
            // but late in a run nearly every member joins the first or second front, where a
            // linear search stops sooner.)
            let last_rows = &mut self.last_rows;
            last_rows.clear();
            for &i in order {
                let (p1, p2) = (pop[i].f[0], pop[i].f[1]);
                let k = last_rows
                    .iter()
                    .position(|&[q1, q2]| q2 > p2 || (q1 == p1 && q2 == p2))
                    .unwrap_or_else(|| {
                        last_rows.push([p1, p2]);
                        last_rows.len() - 1
                    });
                last_rows[k] = [p1, p2];
                join(fronts, k, i);
            }
            return;
        }
        if feasible && m == 3 {
            // per front: (f2, f3) steps, f2 increasing, f3 decreasing (staircases of earlier
            // sorts are reused, emptied)
            let stairs = &mut self.stairs;
            for &i in order {
                let (f1, x, y) = (pop[i].f[0], pop[i].f[1], pop[i].f[2]);
                // Every earlier q has q.f1 ≤ p.f1, so front k holds a dominator iff some
                // member has (f2, f3) ≤ p's, i.e. iff the front's staircase (its members'
                // minimal points in the (f2, f3) plane) has, at the last step with
                // f2 ≤ p.f2, an f3 below p.f3 (Kung, Luccio & Preparata 1975; Jensen 2003).
                // O(log n) per front instead of a scan of the front. Ties are exact too: each
                // step keeps the f1 of the first member (smallest f1) at its (f2, f3); a step
                // with p's f3 dominates p if its f2 is smaller, or if it is p's (f2, f3) point
                // with a smaller f1 (an equal f1 is a duplicate, which does not dominate). No
                // other member can: the staircase's f3 strictly decreases, so no earlier step
                // has f3 ≤ p.f3. The search's result in the front p joins (the last one
                // searched) is where the insertion goes.
                let mut landing_step = 0;
                let k = stairs[..fronts.len()]
                    .iter()
                    .position(|stair| {
                        let step = stair.partition_point(|&(f2, _, _)| f2 <= x);
                        landing_step = step;
                        match step.checked_sub(1).map(|i| stair[i]) {
                            None => true,
                            Some((_, f3, _)) if f3 > y => true,
                            Some((_, f3, _)) if f3 < y => false,
                            Some((f2, _, first_f1)) => f2 == x && first_f1 >= f1,
                        }
                    })
                    .unwrap_or_else(|| {
                        landing_step = 0;
                        if stairs.len() == fronts.len() {
                            stairs.push(Vec::new());
                        }
                        stairs[fronts.len()].clear();
                        fronts.len()
                    });
                join(fronts, k, i);
                staircase_insert(&mut stairs[k], landing_step, x, y, f1);
            }
            return;
        }
        for &i in order {
            // Later members of a front are closer to p in the sort order, hence likelier to
            // dominate it: search backwards.
            let p = &pop[i];
            let k = fronts
                .iter()
                .position(|front| {
                    !front
                        .iter()
                        .rev()
                        .any(|&j| constrained_dominates(&pop[j], p))
                })
                .unwrap_or(fronts.len());
            join(fronts, k, i);
        }
    }
}

/// Add the point (x, y) to a staircase of minimal points (x strictly increasing, y strictly
/// decreasing), dropping the steps it weakly dominates; a point weakly dominated by a step is
/// not added. `first` (the point's f1) is kept with a new step: members arrive in increasing
/// f1, so it is the smallest f1 at that (x, y). `at` is the number of steps with
/// f2 ≤ x (the query's binary search, done once for both).
fn staircase_insert(stair: &mut Vec<(f64, f64, f64)>, mut at: usize, x: f64, y: f64, first: f64) {
    debug_assert_eq!(at, stair.partition_point(|&(sx, _, _)| sx <= x));
    if at > 0 && stair[at - 1].1 <= y {
        return;
    }
    if at > 0 && stair[at - 1].0 == x {
        at -= 1;
    }
    let end = at
        + stair[at..]
            .iter()
            .take_while(|&&(_, sy, _)| sy >= y)
            .count();
    // (`splice` does the same, with an iterator's overhead on every one of the pool's
    // insertions)
    match end - at {
        0 => stair.insert(at, (x, y, first)),
        1 => stair[at] = (x, y, first),
        _ => {
            stair[at] = (x, y, first);
            stair.drain(at + 1..end);
        }
    }
}

#[cfg(test)]
mod tests;
