//! Hashing as pbrt-v4 does it (`util/hash.h`): MurmurHash64A over the bytes
//! of the values, the `MixBits` 64-bit finaliser, and `Hash(args...)`.
//!
//! Samplers derive every random decision from these, so they must match
//! pbrt-v4 bit for bit: `hash(&(pixel, dimension, seed))` hashes the same 16
//! bytes (`[i32; 2]`, `i32`, `i32`, little-endian, packed with no padding) as
//! pbrt-v4's `Hash(Point2i, int, int)`.
//!
//! * MurmurHash64A is Austin Appleby's MurmurHash2 64-bit variant for 64-bit
//!   platforms (SMHasher, "Murmur2B"); the tail bytes are mixed in as the
//!   reference does (little-endian).
//! * `mix_bits` is the 64-bit mixer from David Stafford, "Better Bit Mixing"
//!   (2011), with the multipliers and shifts pbrt-v4 uses.

/// MurmurHash64A of `key` with `seed` (pbrt-v4 `MurmurHash64A`).
#[inline]
pub fn murmur_hash64a(key: &[u8], seed: u64) -> u64 {
    const M: u64 = 0xc6a4a7935bd1e995;
    const R: u32 = 47;
    let mut h = seed ^ (key.len() as u64).wrapping_mul(M);
    let mut chunks = key.chunks_exact(8);
    for chunk in &mut chunks {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let mut k = u64::from_le_bytes(word);
        k = k.wrapping_mul(M);
        k ^= k >> R;
        k = k.wrapping_mul(M);
        h ^= k;
        h = h.wrapping_mul(M);
    }
    let tail = chunks.remainder();
    if !tail.is_empty() {
        for (i, &b) in tail.iter().enumerate() {
            h ^= (b as u64) << (8 * i);
        }
        h = h.wrapping_mul(M);
    }
    h ^= h >> R;
    h = h.wrapping_mul(M);
    h ^= h >> R;
    h
}

/// pbrt-v4 `MixBits`: a bijective 64-bit finaliser.
#[inline]
pub fn mix_bits(mut v: u64) -> u64 {
    v ^= v >> 31;
    v = v.wrapping_mul(0x7fb5d329728ea185);
    v ^= v >> 27;
    v = v.wrapping_mul(0x81dadef4bc2dd44d);
    v ^= v >> 33;
    v
}

/// Room for the arguments of one [`hash`] call (pbrt-v4 hashes at most a
/// few scalars and points at a time).
const HASH_BUFFER_BYTES: usize = 64;

/// The bytes of a `hash` call's arguments, packed as pbrt-v4's
/// `hashRecursiveCopy` packs them (each value's native bytes, one after the
/// other, no padding).
pub struct HashBuffer {
    bytes: [u8; HASH_BUFFER_BYTES],
    len: usize,
}

impl HashBuffer {
    #[inline]
    pub fn new() -> HashBuffer {
        HashBuffer {
            bytes: [0; HASH_BUFFER_BYTES],
            len: 0,
        }
    }

    /// Appends raw bytes. Bytes past the buffer's capacity are dropped; no
    /// caller in this crate hashes more than 32 bytes.
    #[inline]
    pub fn push(&mut self, b: &[u8]) {
        let n = b.len().min(HASH_BUFFER_BYTES - self.len);
        self.bytes[self.len..self.len + n].copy_from_slice(&b[..n]);
        self.len += n;
    }

    #[inline]
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..self.len]
    }

    /// MurmurHash64A of the bytes with seed 0, as pbrt-v4's `Hash`.
    #[inline]
    pub fn finish(&self) -> u64 {
        murmur_hash64a(self.as_bytes(), 0)
    }
}

impl Default for HashBuffer {
    fn default() -> Self {
        HashBuffer::new()
    }
}

/// A value [`hash`] can take: it appends its bytes as C++ would lay them out
/// (little-endian on every platform pbrt-v4 runs on; we use little-endian
/// everywhere so that hashes do not depend on the host).
pub trait HashInput {
    fn append(&self, buf: &mut HashBuffer);
}

macro_rules! hash_input_le {
    ($($t:ty),*) => {$(
        impl HashInput for $t {
            #[inline]
            fn append(&self, buf: &mut HashBuffer) {
                buf.push(&self.to_le_bytes());
            }
        }
    )*};
}
hash_input_le!(u8, i8, u16, i16, u32, i32, u64, i64, f32, f64);

impl<T: HashInput, const N: usize> HashInput for [T; N] {
    fn append(&self, buf: &mut HashBuffer) {
        for v in self {
            v.append(buf);
        }
    }
}

impl<T: HashInput + ?Sized> HashInput for &T {
    fn append(&self, buf: &mut HashBuffer) {
        (**self).append(buf);
    }
}

impl<A: HashInput, B: HashInput> HashInput for (A, B) {
    fn append(&self, buf: &mut HashBuffer) {
        self.0.append(buf);
        self.1.append(buf);
    }
}

impl<A: HashInput, B: HashInput, C: HashInput> HashInput for (A, B, C) {
    fn append(&self, buf: &mut HashBuffer) {
        self.0.append(buf);
        self.1.append(buf);
        self.2.append(buf);
    }
}

impl<A: HashInput, B: HashInput, C: HashInput, D: HashInput> HashInput for (A, B, C, D) {
    fn append(&self, buf: &mut HashBuffer) {
        self.0.append(buf);
        self.1.append(buf);
        self.2.append(buf);
        self.3.append(buf);
    }
}

/// pbrt-v4 `Hash(args...)`: MurmurHash64A (seed 0) of the arguments' bytes.
/// Several arguments are passed as a tuple: `hash(&(p, dim, seed))`.
#[inline]
pub fn hash<T: HashInput + ?Sized>(v: &T) -> u64 {
    let mut buf = HashBuffer::new();
    v.append(&mut buf);
    buf.finish()
}

/// pbrt-v4 `HashBuffer(ptr, n, seed)`: MurmurHash64A of a slice's bytes.
pub fn hash_slice<T: HashInput>(values: &[T], seed: u64) -> u64 {
    let mut bytes = Vec::new();
    for v in values {
        let mut b = HashBuffer::new();
        v.append(&mut b);
        bytes.extend_from_slice(b.as_bytes());
    }
    murmur_hash64a(&bytes, seed)
}

/// pbrt-v4 `HashFloat(args...)`: the low 32 bits of [`hash`] as a float in
/// [0, 1).
#[inline]
pub fn hash_float<T: HashInput + ?Sized>(v: &T) -> f32 {
    (hash(v) as u32) as f32 * (1.0 / 4294967296.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SMHasher's verification value for MurmurHash64A ("Murmur2B"):
    /// hash keys {0}, {0,1}, ... of lengths 0..255 with seed 256 - len,
    /// concatenate the 64-bit results little-endian, hash that with seed 0,
    /// and read the first four bytes. Published: 0x1F0D3804.
    #[test]
    fn murmur_hash64a_matches_smhasher_verification() {
        let key: Vec<u8> = (0..=255u8).collect();
        let mut hashes = Vec::with_capacity(256 * 8);
        for len in 0..256usize {
            let h = murmur_hash64a(&key[..len], (256 - len) as u64);
            hashes.extend_from_slice(&h.to_le_bytes());
        }
        let fin = murmur_hash64a(&hashes, 0).to_le_bytes();
        let verification = u32::from_le_bytes([fin[0], fin[1], fin[2], fin[3]]);
        assert_eq!(verification, 0x1F0D3804);
    }

    #[test]
    fn hash_is_hash_of_packed_bytes() {
        // pbrt-v4's hash_test VarArgs: Hash(x) == HashBuffer(&x, 1).
        let (a, b, c) = (7i32, -3i32, 0x12345678u32);
        let mut bytes = Vec::new();
        bytes.extend_from_slice(&a.to_le_bytes());
        bytes.extend_from_slice(&b.to_le_bytes());
        bytes.extend_from_slice(&c.to_le_bytes());
        assert_eq!(hash(&(a, b, c)), murmur_hash64a(&bytes, 0));
        assert_eq!(hash(&([a, b], c)), murmur_hash64a(&bytes, 0));
        assert_eq!(hash(&1.5f32), hash_slice(&[1.5f32], 0));
    }

    /// MixBits is a bijection: undo each step (xor-shift by >= 32 bits is its
    /// own inverse; the multipliers are odd, so invertible mod 2^64).
    #[test]
    fn mix_bits_is_invertible() {
        fn inv_mul(a: u64) -> u64 {
            // Newton iteration for the inverse of an odd number mod 2^64.
            let mut x = a;
            for _ in 0..6 {
                x = x.wrapping_mul(2u64.wrapping_sub(a.wrapping_mul(x)));
            }
            x
        }
        fn unxorshift(v: u64, s: u32) -> u64 {
            // x ^= x >> s is undone by iterating x = v ^ (x >> s).
            let mut x = v;
            for _ in 0..(64 / s + 1) {
                x = v ^ (x >> s);
            }
            x
        }
        let (m1, m2) = (0x7fb5d329728ea185u64, 0x81dadef4bc2dd44du64);
        let mut rng = 0x9e3779b97f4a7c15u64;
        for _ in 0..1000 {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let v = rng;
            let mut x = mix_bits(v);
            x = unxorshift(x, 33);
            x = x.wrapping_mul(inv_mul(m2));
            x = unxorshift(x, 27);
            x = x.wrapping_mul(inv_mul(m1));
            x = unxorshift(x, 31);
            assert_eq!(x, v);
        }
    }

    /// pbrt-v4's hash_test Collisions, made to check something (its sets are
    /// never filled): over Hash(i), i < 10^5, the 64-bit hashes never
    /// collide and never equal i, and the 32-bit halves collide no more than
    /// the birthday bound allows (expected 10^10 / 2^33 = 1.2 pairs).
    #[test]
    fn no_collisions() {
        let n = 100_000i32;
        let mut full: Vec<u64> = (0..n).map(|i| hash(&i)).collect();
        for (i, &h) in full.iter().enumerate() {
            assert_ne!(h, i as u64);
        }
        let collisions = |mut v: Vec<u32>| {
            v.sort_unstable();
            v.windows(2).filter(|w| w[0] == w[1]).count()
        };
        assert!(collisions(full.iter().map(|&h| h as u32).collect()) <= 8);
        assert!(collisions(full.iter().map(|&h| (h >> 32) as u32).collect()) <= 8);
        full.sort_unstable();
        assert!(full.windows(2).all(|w| w[0] != w[1]));
    }
}
