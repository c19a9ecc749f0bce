//! Fast draws from a Xoshiro256++ stream, the generator of both engines.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The generator of every stream.
pub type Xoshiro = Xoshiro256PlusPlus;

/// Uniform in [0, 1).
#[inline]
pub fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniform in (0, 1].
#[inline]
pub fn uniform_open0(rng: &mut Xoshiro256PlusPlus) -> f64 {
    1.0 - uniform(rng)
}

/// Uniform integer in [0, n) (Lemire's multiply-shift; bias below 2^-32 for n < 2^32).
#[inline]
pub fn below(rng: &mut Xoshiro256PlusPlus, n: usize) -> usize {
    ((u128::from(rng.next_u64()) * n as u128) >> 64) as usize
}

/// Standard normal.
#[inline]
pub fn normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    StandardNormal.sample(rng)
}

/// A replica's stream: the seed's stream advanced by `stream` long jumps (2^192 draws each),
/// so replicas never overlap and do not depend on how many threads run them.
pub fn stream(seed: u64, stream: usize) -> Xoshiro256PlusPlus {
    use rand::SeedableRng;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    for _ in 0..stream {
        rng.long_jump();
    }
    rng
}
