//! numpy's legacy global RNG (`np.random.seed(s)`, `np.random.rand()`, `np.random.randn()`),
//! bit for bit. Hand-written because the benchmark's draws and the iLQR's initial guess must
//! equal the reference's exactly; no maintained crate reproduces numpy's legacy streams.
//!
//! The reference benchmarker draws every random number from numpy's legacy `RandomState`:
//! a 32-bit Mersenne Twister (Matsumoto & Nishimura 1998) seeded with `init_genrand(s)` and
//! turned into doubles in `[0, 1)` as
//!
//! ```text
//! a = next_u32() >> 5;  b = next_u32() >> 6;  rand() = (a·2²⁶ + b) / 2⁵³
//! ```
//!
//! so the same seed gives the same start states, perturbations and parameter changes as
//! `np.random.seed(seed)` before the reference's `benchmark()`.

const N: usize = 624;
const M: usize = 397;
const MATRIX_A: u32 = 0x9908_b0df;
const UPPER_MASK: u32 = 0x8000_0000;
const LOWER_MASK: u32 = 0x7fff_ffff;

/// The MT19937 generator with numpy's `random_sample` and legacy `gauss` conversions.
#[derive(Clone)]
pub struct Mt19937 {
    state: Box<[u32; N]>,
    index: usize,
    gauss: Option<f64>,
}

impl std::fmt::Debug for Mt19937 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mt19937").field("index", &self.index).finish_non_exhaustive()
    }
}

impl Mt19937 {
    /// Seed like `np.random.seed(seed)` (`init_genrand`).
    pub fn new(seed: u32) -> Self {
        let mut state = Box::new([0u32; N]);
        state[0] = seed;
        for i in 1..N {
            let prev = state[i - 1];
            state[i] = 1_812_433_253u32.wrapping_mul(prev ^ (prev >> 30)).wrapping_add(i as u32);
        }
        Self { state, index: N, gauss: None }
    }

    fn refill(&mut self) {
        let s = &mut self.state;
        for i in 0..N {
            let y = (s[i] & UPPER_MASK) | (s[(i + 1) % N] & LOWER_MASK);
            let mag = if y & 1 == 1 { MATRIX_A } else { 0 };
            s[i] = s[(i + M) % N] ^ (y >> 1) ^ mag;
        }
        self.index = 0;
    }

    /// The next 32-bit output (tempered).
    pub fn next_u32(&mut self) -> u32 {
        if self.index >= N {
            self.refill();
        }
        let mut y = self.state[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^ (y >> 18)
    }

    /// A double in `[0, 1)` with 53 random bits, exactly numpy's `rand()`.
    pub fn rand(&mut self) -> f64 {
        let a = f64::from(self.next_u32() >> 5);
        let b = f64::from(self.next_u32() >> 6);
        (a * 67_108_864.0 + b) / 9_007_199_254_740_992.0
    }

    /// A standard normal draw, exactly numpy's legacy `randn()` (`legacy_gauss`): the polar
    /// Box–Muller method on pairs of `rand()`, the second value of each pair kept for the
    /// next call,
    ///
    /// ```text
    /// repeat x₁ = 2·rand() − 1, x₂ = 2·rand() − 1, r² = x₁² + x₂²  until 0 < r² < 1
    /// f = √(−2·ln r² / r²);  return f·x₂, keep f·x₁
    /// ```
    pub fn randn(&mut self) -> f64 {
        if let Some(g) = self.gauss.take() {
            return g;
        }
        loop {
            let x1 = 2.0 * self.rand() - 1.0;
            let x2 = 2.0 * self.rand() - 1.0;
            let r2 = x1 * x1 + x2 * x2;
            if r2 < 1.0 && r2 != 0.0 {
                let f = (-2.0 * r2.ln() / r2).sqrt();
                self.gauss = Some(f * x1);
                return f * x2;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_numpy_seed_0() {
        // np.random.seed(0); np.random.rand(4)
        let mut r = Mt19937::new(0);
        let expected = [0.5488135039273248, 0.7151893663724195, 0.6027633760716439, 0.5448831829968969];
        for e in expected {
            assert_eq!(r.rand(), e);
        }
    }

    #[test]
    fn matches_the_reference_mt19937_output() {
        // init_genrand(5489): the canonical first outputs of mt19937ar.c
        let mut r = Mt19937::new(5489);
        assert_eq!(r.next_u32(), 3_499_211_612);
        assert_eq!(r.next_u32(), 581_869_302);
        // the 10000th output of the default-seeded generator (C++ std::mt19937 requirement)
        let mut r = Mt19937::new(5489);
        let last = (0..10_000).map(|_| r.next_u32()).last();
        assert_eq!(last, Some(4_123_659_995));
    }

    #[test]
    fn randn_matches_numpy_seed_0() {
        // np.random.seed(0); np.random.randn(4)
        let mut r = Mt19937::new(0);
        for e in [1.764052345967664, 0.4001572083672233, 0.9787379841057392, 2.240893199201458] {
            assert_eq!(r.randn(), e);
        }
    }

    #[test]
    fn seed_42_first_draw() {
        // np.random.seed(42); np.random.rand()
        assert_eq!(Mt19937::new(42).rand(), 0.3745401188473625);
    }
}
