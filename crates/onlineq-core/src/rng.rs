//! Named, portable random streams.
//!
//! Every random draw in onlineq comes from a [`Rng`] (xoshiro256++ seeded through SplitMix64), whose
//! seed is derived from the run seed and a stream *name* by [`derive_seed`]. The streams are:
//!
//! | name          | what it draws                                              |
//! |---------------|------------------------------------------------------------|
//! | `"rooms"`     | the training rooms, start poses and goals (room k uses [`derive_index`]) |
//! | `"weights"`   | the initial network weights                                |
//! | `"exploration"` | the action choices (Boltzmann, eq. 15, or ε-greedy)     |
//! | `"test-rooms"`| the rooms of an evaluation (never the training rooms)      |
//! | `"test-exploration"` | the action draws of an evaluation or a trajectory (`train::evaluate`) |
//! | `"acting"`    | the draws of `Agent.act`/`predict` in Python (never the learner's stream) |
//!
//! The algorithms are fixed here (not taken from a crate) so that the same seed gives the same bits on
//! every platform and in every future version.

/// SplitMix64 step: the standard 64-bit finaliser, used to expand seeds.
#[inline]
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// 64-bit FNV-1a hash of a stream name.
fn fnv1a(name: &str) -> u64 {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// Seed of the stream `name` of a run with seed `seed`: `splitmix64(seed ^ fnv1a(name))`.
pub fn derive_seed(seed: u64, name: &str) -> u64 {
    let mut s = seed ^ fnv1a(name);
    splitmix64(&mut s)
}

/// Seed of item `index` of a stream (room k of a room sequence): `splitmix64(seed + index·φ)`.
pub fn derive_index(seed: u64, index: u64) -> u64 {
    let mut s = seed.wrapping_add(index.wrapping_mul(0xD1B5_4A32_D192_ED03));
    splitmix64(&mut s)
}

/// xoshiro256++ generator (Blackman & Vigna), seeded by SplitMix64.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// A generator whose state is four SplitMix64 outputs of `seed`.
    pub fn from_seed(seed: u64) -> Self {
        let mut st = seed;
        let s = [
            splitmix64(&mut st),
            splitmix64(&mut st),
            splitmix64(&mut st),
            splitmix64(&mut st),
        ];
        Rng { s }
    }

    /// The generator of stream `name` of run `seed` (see [`derive_seed`]).
    pub fn stream(seed: u64, name: &str) -> Self {
        Rng::from_seed(derive_seed(seed, name))
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1), with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    #[inline]
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform integer in lo..=hi (inclusive), by Lemire-free rejection-free multiply-shift.
    #[inline]
    pub fn int_inclusive(&mut self, lo: u32, hi: u32) -> u32 {
        debug_assert!(lo <= hi);
        let n = u64::from(hi - lo) + 1;
        lo + ((u128::from(self.next_u64()) * u128::from(n)) >> 64) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_and_repeat() {
        let a = derive_seed(7, "rooms");
        let b = derive_seed(7, "weights");
        assert_ne!(a, b);
        assert_eq!(a, derive_seed(7, "rooms"));
        let mut r1 = Rng::from_seed(a);
        let mut r2 = Rng::from_seed(a);
        for _ in 0..100 {
            assert_eq!(r1.next_u64(), r2.next_u64());
        }
    }

    #[test]
    fn uniform_in_unit_interval_with_sane_mean() {
        let mut r = Rng::from_seed(1);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        assert!((sum / n as f64 - 0.5).abs() < 0.01);
    }

    #[test]
    fn int_inclusive_covers_range() {
        let mut r = Rng::from_seed(3);
        let mut seen = [0u32; 3];
        for _ in 0..3000 {
            let k = r.int_inclusive(3, 5);
            assert!((3..=5).contains(&k));
            seen[(k - 3) as usize] += 1;
        }
        assert!(seen.iter().all(|&c| c > 800));
    }

    #[test]
    fn splitmix_reference_value() {
        // First output of SplitMix64 seeded with 0 (published reference value).
        let mut s = 0u64;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
    }
}
