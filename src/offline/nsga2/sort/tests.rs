use super::*;
use crate::offline::nsga2::tests::ind;
use crate::offline::rng::Rng;

#[test]
fn dominance_is_strict_and_irreflexive() {
    assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
    assert!(dominates(&[0.0, 0.0], &[1.0, 1.0]));
    assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0]));
    assert!(!dominates(&[1.0, 3.0], &[2.0, 2.0]));
    assert!(!dominates(&[2.0, 2.0], &[1.0, 3.0]));
}

#[test]
fn constrained_dominance_prefers_feasible_then_smaller_violation() {
    let feasible_bad = ind(&[10.0, 10.0], 0.0);
    let infeasible_good = ind(&[0.0, 0.0], 0.5);
    let more_infeasible = ind(&[0.0, 0.0], 2.0);
    assert!(constrained_dominates(&feasible_bad, &infeasible_good));
    assert!(!constrained_dominates(&infeasible_good, &feasible_bad));
    assert!(constrained_dominates(&infeasible_good, &more_infeasible));
    assert!(!constrained_dominates(&more_infeasible, &infeasible_good));
}

#[test]
fn sorting_finds_the_known_fronts() {
    // Front 0: (1,4) (2,2) (4,1); front 1: (3,4) (4,3); front 2: (5,5); infeasible last.
    let pop = vec![
        ind(&[3.0, 4.0], 0.0),
        ind(&[1.0, 4.0], 0.0),
        ind(&[5.0, 5.0], 0.0),
        ind(&[2.0, 2.0], 0.0),
        ind(&[0.0, 0.0], 1.0),
        ind(&[4.0, 3.0], 0.0),
        ind(&[4.0, 1.0], 0.0),
    ];
    let fronts = non_dominated_sort(&pop);
    assert_eq!(fronts, vec![vec![1, 3, 6], vec![0, 5], vec![2], vec![4]]);
}

#[test]
fn sorting_agrees_with_brute_force_rank_definition() {
    // Rank k = dominated only by members of ranks < k: check on random points, with 3
    // objectives (general path) and 2 (the two-objective shortcut), with ties and
    // duplicates from coarse rounding.
    let mut rng = Rng::new(11);
    let three: Vec<Individual> = (0..60)
        .map(|_| {
            ind(
                &[rng.uniform(), rng.uniform(), (rng.uniform() * 4.0).floor()],
                0.0,
            )
        })
        .collect();
    let two: Vec<Individual> = (0..80)
        .map(|_| {
            ind(
                &[(rng.uniform() * 6.0).floor(), (rng.uniform() * 6.0).floor()],
                0.0,
            )
        })
        .collect();
    check_ranks(&three);
    check_ranks(&two);
    // one objective with ties and both zeros (each value its own front, equal values
    // one front), and none (a single front)
    let one: Vec<Individual> = (0..50)
        .map(|_| ind(&[coarse_value(&mut rng, 5.0)], 0.0))
        .collect();
    check_ranks(&one);
    assert_eq!(
        non_dominated_sort(&[ind(&[1.0], 0.0), ind(&[1.0], 0.0), ind(&[2.0], 0.0)]),
        vec![vec![0, 1], vec![2]]
    );
    let none: Vec<Individual> = (0..4).map(|_| ind(&[], 0.0)).collect();
    check_ranks(&none);
    assert_eq!(non_dominated_sort(&none), vec![vec![0, 1, 2, 3]]);
}

#[test]
fn three_objective_sort_is_exact_with_ties_duplicates_and_signed_zeros() {
    // Coarse values in every objective: ties in f1, f2 and f3 at once, exact duplicates,
    // and −0.0 next to +0.0 (equal as numbers, distinct in `total_cmp`'s order), on
    // pools small and larger than 256 (the two paths of the f2 order); then the same
    // with infinite objectives among them.
    let mut rng = Rng::new(29);
    for (size, levels) in [(40, 2.0), (120, 3.0), (200, 4.0), (300, 3.0), (90, 8.0)] {
        let value = |rng: &mut Rng| coarse_value(rng, levels);
        let with_infinities = |rng: &mut Rng| match rng.index(12) {
            0 => f64::INFINITY,
            1 => f64::NEG_INFINITY,
            _ => value(rng),
        };
        let pop: Vec<Individual> = (0..size)
            .map(|_| ind(&[value(&mut rng), value(&mut rng), value(&mut rng)], 0.0))
            .collect();
        check_ranks(&pop);
        let pop: Vec<Individual> = (0..size)
            .map(|_| {
                let f = [(); 3].map(|_| with_infinities(&mut rng));
                ind(&f, 0.0)
            })
            .collect();
        check_ranks(&pop);
    }
}

/// One of 0, 1, …, levels − 1 (floored uniform), the zero as −0.0 half the time: ties,
/// duplicates and both zeros.
fn coarse_value(rng: &mut Rng, levels: f64) -> f64 {
    let v = (rng.uniform() * levels).floor();
    if v == 0.0 && rng.coin() {
        -0.0
    } else {
        v
    }
}

fn check_ranks(pop: &[Individual]) {
    let fronts = non_dominated_sort(pop);
    let mut rank = vec![usize::MAX; pop.len()];
    for (r, f) in fronts.iter().enumerate() {
        for &i in f {
            rank[i] = r;
        }
    }
    assert!(rank.iter().all(|&r| r != usize::MAX));
    for i in 0..pop.len() {
        let dominators: Vec<usize> = (0..pop.len())
            .filter(|&j| dominates(&pop[j].f, &pop[i].f))
            .collect();
        let expected = dominators.iter().map(|&j| rank[j] + 1).max().unwrap_or(0);
        assert_eq!(rank[i], expected, "point {i}");
    }
}

#[test]
fn packed_positions_give_the_key_order() {
    // Values that collide in the words' top 56 lead bits (equal, or differing only in the
    // lowest mantissa bits), signed zeros, infinities, sizes to the limit; two-part keys
    // whose second part decides among equal leads.
    let mut rng = Rng::new(11);
    let value = |rng: &mut Rng| match rng.index(4) {
        0 => (rng.uniform() * 3.0).floor(),
        1 => f64::from_bits(1.0f64.to_bits() + rng.index(512) as u64),
        2 => [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY][rng.index(4)],
        _ => rng.uniform() - 0.5,
    };
    let mut words = Vec::new();
    for trial in 0..300 {
        let n = 1 + rng.index(PACKED_MAX);
        let rows: Vec<(f64, f64)> = (0..n).map(|_| (value(&mut rng), value(&mut rng))).collect();
        let key = |w: usize| (total_order_key(rows[w].0), total_order_key(rows[w].1), w);
        let mut want: Vec<usize> = (0..n).collect();
        want.sort_by_key(|&w| key(w));
        let got: Vec<usize> = packed_positions(n, |w| key(w).0, key, &mut words).collect();
        assert_eq!(got, want, "trial {trial}, n = {n}");
    }
}

#[test]
fn the_packed_pool_order_is_the_key_order() {
    // The pool's sort order (the fronts' order, hence the crowding's ties) from packed words
    // equals the key tuples' order; a pool beyond the packed limit gets exact ranks too.
    let mut rng = Rng::new(5);
    let mut ws = SortWorkspace::default();
    for trial in 0..60 {
        let m = 1 + trial % 3;
        let n = 1 + rng.index(PACKED_MAX);
        let pop: Vec<Individual> = (0..n)
            .map(|_| {
                ind(
                    &(0..m)
                        .map(|_| coarse_value(&mut rng, 6.0))
                        .collect::<Vec<_>>(),
                    0.0,
                )
            })
            .collect();
        ws.sort(&pop);
        let packed = ws.order.clone();
        ws.order.clear();
        ws.order_by_keys(&pop, true);
        assert_eq!(packed, ws.order, "trial {trial}, m = {m}, n = {n}");
    }
    let pop: Vec<Individual> = (0..PACKED_MAX + 44)
        .map(|_| {
            ind(
                &(0..3)
                    .map(|_| coarse_value(&mut rng, 8.0))
                    .collect::<Vec<_>>(),
                0.0,
            )
        })
        .collect();
    check_ranks(&pop);
}
