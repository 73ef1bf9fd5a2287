//! A small seeded pseudo-random generator (xoshiro256**, seeded through splitmix64).
//!
//! Hand-written rather than a crate because the optimiser needs exactly four things —
//! a seed, uniform doubles, uniform indices and fair coins — and must produce the same stream on every
//! platform and every future build (a crate upgrade that changed its stream would silently
//! change every "reproducible" run).

/// xoshiro256** (Blackman & Vigna, 2018). Not cryptographic; period 2^256 − 1.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
    /// unused bits of the last word drawn for [`Rng::coin`], lowest first
    coin_bits: u64,
    /// how many of `coin_bits` are unused
    coin_left: u32,
}

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// A generator whose whole stream is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        let s = [
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
        ];
        Rng {
            s,
            coin_bits: 0,
            coin_left: 0,
        }
    }

    /// Next raw 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// Uniform double in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform index in 0..n (n > 0): Lemire's multiply-shift (ACM TOMACS 2019) — the high
    /// word of a 128-bit product, with rejection of the few low words that would bias it.
    /// One multiplication instead of the two 64-bit divisions of a modulo with rejection;
    /// the division only runs in the rare (probability < n/2⁶⁴) rejection branch.
    pub fn index(&mut self, n: usize) -> usize {
        assert!(n > 0, "index range must be non-empty");
        let n = n as u64;
        let mut m = u128::from(self.next_u64()) * u128::from(n);
        if (m as u64) < n {
            let threshold = n.wrapping_neg() % n;
            while (m as u64) < threshold {
                m = u128::from(self.next_u64()) * u128::from(n);
            }
        }
        (m >> 64) as usize
    }

    /// A fair coin: one bit of a 64-bit word, so that 64 coins cost one generator step.
    /// (xoshiro256**'s scrambler makes every output bit usable, the low ones included.)
    pub fn coin(&mut self) -> bool {
        if self.coin_left == 0 {
            self.coin_bits = self.next_u64();
            self.coin_left = 64;
        }
        let bit = self.coin_bits & 1 == 1;
        self.coin_bits >>= 1;
        self.coin_left -= 1;
        bit
    }

    /// A uniform double in [0, 1) (the word's top 53 bits) and a fair coin (its lowest bit,
    /// which the double does not use) from one generator step.
    pub fn uniform_and_coin(&mut self) -> (f64, bool) {
        let w = self.next_u64();
        ((w >> 11) as f64 * (1.0 / (1u64 << 53) as f64), w & 1 == 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_and_different_seed_differs() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let mut c = Rng::new(8);
        let va: Vec<u64> = (0..16).map(|_| a.next_u64()).collect();
        let vb: Vec<u64> = (0..16).map(|_| b.next_u64()).collect();
        let vc: Vec<u64> = (0..16).map(|_| c.next_u64()).collect();
        assert_eq!(va, vb);
        assert_ne!(va, vc);
    }

    #[test]
    fn uniform_is_in_unit_interval_with_mean_near_half() {
        let mut r = Rng::new(1);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        // Standard error of the mean is 1/sqrt(12 n) ≈ 9e-4; 5 sigma.
        assert!((sum / n as f64 - 0.5).abs() < 5e-3);
    }

    #[test]
    fn index_is_uniform_and_in_range() {
        // Chi-square over 7 cells (6 degrees of freedom): the 99.9 % quantile is 22.5.
        let mut r = Rng::new(3);
        let n = 70_000;
        let mut seen = [0usize; 7];
        for _ in 0..n {
            seen[r.index(7)] += 1;
        }
        let e = n as f64 / 7.0;
        let chi2: f64 = seen.iter().map(|&k| (k as f64 - e).powi(2) / e).sum();
        assert!(chi2 < 22.5, "{seen:?}, chi2 {chi2}");
        // Near the top of the range the rejection branch matters: still in range.
        let big = usize::MAX / 3 * 2;
        assert!((0..1000).all(|_| r.index(big) < big));
        assert!((0..100).all(|_| r.index(1) == 0));
    }

    #[test]
    fn coins_are_fair_and_independent_of_their_neighbours() {
        // Frequency of heads and of the four (previous, next) pairs, 5 sigma.
        let mut r = Rng::new(17);
        let n = 200_000;
        let coins: Vec<bool> = (0..n).map(|_| r.coin()).collect();
        let heads = coins.iter().filter(|&&c| c).count() as f64 / n as f64;
        assert!(
            (heads - 0.5).abs() < 5.0 * (0.25 / n as f64).sqrt(),
            "{heads}"
        );
        let mut pairs = [0usize; 4];
        for w in coins.windows(2) {
            pairs[(w[0] as usize) * 2 + w[1] as usize] += 1;
        }
        let m = (n - 1) as f64;
        for k in pairs {
            let q = k as f64 / m;
            assert!((q - 0.25).abs() < 5.0 * (0.1875 / m).sqrt(), "{pairs:?}");
        }
        // The coin of `uniform_and_coin` is independent of its double's halves.
        let mut both = [0usize; 4];
        for _ in 0..n {
            let (u, c) = r.uniform_and_coin();
            assert!((0.0..1.0).contains(&u));
            both[(u < 0.5) as usize * 2 + c as usize] += 1;
        }
        for k in both {
            let q = k as f64 / n as f64;
            assert!(
                (q - 0.25).abs() < 5.0 * (0.1875 / n as f64).sqrt(),
                "{both:?}"
            );
        }
    }
}
