//! The first 1000 primes (pbrt-v4 `util/primes.h`, `Primes[PrimeTableSize]`):
//! the bases of the Halton sequence's dimensions. Computed at compile time
//! by trial division rather than carried as a table.

/// pbrt-v4 `PrimeTableSize`.
pub const PRIME_TABLE_SIZE: usize = 1000;

/// The first [`PRIME_TABLE_SIZE`] primes, 2 to 7919.
pub static PRIMES: [i32; PRIME_TABLE_SIZE] = compute_primes();

const fn compute_primes() -> [i32; PRIME_TABLE_SIZE] {
    let mut primes = [0i32; PRIME_TABLE_SIZE];
    let mut n = 0usize;
    let mut candidate = 2i32;
    while n < PRIME_TABLE_SIZE {
        let mut is_prime = true;
        let mut i = 0usize;
        while i < n {
            let p = primes[i];
            if p * p > candidate {
                break;
            }
            if candidate % p == 0 {
                is_prime = false;
                break;
            }
            i += 1;
        }
        if is_prime {
            primes[n] = candidate;
            n += 1;
        }
        candidate += 1;
    }
    primes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primes_are_the_first_thousand() {
        // Independent check: a sieve of Eratosthenes up to 7919, the
        // 1000th prime (a standard published value).
        let limit = 7920usize;
        let mut composite = vec![false; limit];
        let mut sieve = Vec::new();
        for i in 2..limit {
            if !composite[i] {
                sieve.push(i as i32);
                let mut j = i * i;
                while j < limit {
                    composite[j] = true;
                    j += i;
                }
            }
        }
        assert_eq!(sieve.len(), PRIME_TABLE_SIZE);
        assert_eq!(&PRIMES[..], &sieve[..]);
        assert_eq!(PRIMES[PRIME_TABLE_SIZE - 1], 7919);
        assert_eq!(&PRIMES[..6], &[2, 3, 5, 7, 11, 13]);
    }
}
