//! The discrete Fourier transform of any length, for the spectral filters ([`super::spectral`]).
//!
//! ```text
//! X_k = Σ_j x_j·exp(−2πi·jk/n)          (numpy.fft.fft; the inverse has +i and 1/n)
//! ```
//! Lengths that are powers of two use the iterative radix-2 Cooley–Tukey transform with
//! twiddles evaluated directly (no recurrence, so no drift); every other length uses
//! Bluestein's chirp-z identity `jk = (j² + k² − (k−j)²)/2`, which turns the transform into a
//! circular convolution of power-of-two length `m ≥ 2n − 1`, done with three radix-2 transforms.
//! The chirp angles are reduced as `π·(k² mod 2n)/n`, exact in integers. Rounding is
//! ≈ 1e-15·log₂m relative to the largest coefficient, like pocketfft's (numpy's and scipy's).

use nalgebra::Complex;
use std::f64::consts::PI;

type C = Complex<f64>;

/// The transform of `x` (`inverse`: with `+i` and the `1/n` factor, `numpy.fft.ifft`).
pub fn dft(x: &[C], inverse: bool) -> Vec<C> {
    let n = x.len();
    if n <= 1 {
        return x.to_vec();
    }
    let mut out = if n.is_power_of_two() {
        let mut v = x.to_vec();
        radix2(&mut v, inverse);
        v
    } else {
        bluestein(x, inverse)
    };
    if inverse {
        let s = 1.0 / n as f64;
        for v in out.iter_mut() {
            *v *= s;
        }
    }
    out
}

/// The transform of a real signal (all `n` coefficients).
pub fn dft_real(x: &[f64]) -> Vec<C> {
    let v: Vec<C> = x.iter().map(|&r| C::new(r, 0.0)).collect();
    dft(&v, false)
}

/// In-place radix-2 transform without the `1/n` factor (`data.len()` a power of two).
fn radix2(data: &mut [C], inverse: bool) {
    let n = data.len();
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            data.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    let mut len = 2;
    while len <= n {
        let half = len / 2;
        let twiddles: Vec<C> = (0..half)
            .map(|k| {
                let angle = sign * 2.0 * PI * k as f64 / len as f64;
                C::new(angle.cos(), angle.sin())
            })
            .collect();
        for start in (0..n).step_by(len) {
            for k in 0..half {
                let u = data[start + k];
                let v = data[start + k + half] * twiddles[k];
                data[start + k] = u + v;
                data[start + k + half] = u - v;
            }
        }
        len *= 2;
    }
}

/// Bluestein's transform for any `n` (without the `1/n` factor).
fn bluestein(x: &[C], inverse: bool) -> Vec<C> {
    let n = x.len();
    let m = (2 * n - 1).next_power_of_two();
    let sign = if inverse { 1.0 } else { -1.0 };
    let two_n = 2 * n as u128;
    let chirp: Vec<C> = (0..n)
        .map(|k| {
            let r = ((k as u128 * k as u128) % two_n) as f64;
            let angle = sign * PI * r / n as f64;
            C::new(angle.cos(), angle.sin())
        })
        .collect();
    let mut a = vec![C::new(0.0, 0.0); m];
    for k in 0..n {
        a[k] = x[k] * chirp[k];
    }
    let mut b = vec![C::new(0.0, 0.0); m];
    b[0] = chirp[0].conj();
    for k in 1..n {
        b[k] = chirp[k].conj();
        b[m - k] = chirp[k].conj();
    }
    radix2(&mut a, false);
    radix2(&mut b, false);
    for (ai, bi) in a.iter_mut().zip(&b) {
        *ai *= bi;
    }
    radix2(&mut a, true);
    let s = 1.0 / m as f64;
    (0..n).map(|k| a[k] * s * chirp[k]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(x: &[C]) -> Vec<C> {
        let n = x.len();
        (0..n)
            .map(|k| {
                x.iter()
                    .enumerate()
                    .map(|(j, v)| {
                        let ang = -2.0 * PI * ((j * k) % n) as f64 / n as f64;
                        v * C::new(ang.cos(), ang.sin())
                    })
                    .sum()
            })
            .collect()
    }

    #[test]
    fn every_length_matches_the_definition_and_inverts() {
        for n in [1, 2, 3, 5, 8, 12, 17, 64, 100, 127] {
            let x: Vec<C> = (0..n).map(|i| C::new((i as f64 * 0.7).sin(), (i as f64 * 0.3).cos())).collect();
            let got = dft(&x, false);
            for (a, b) in got.iter().zip(naive(&x)) {
                assert!((a - b).norm() < 1e-11, "n = {n}");
            }
            let back = dft(&got, true);
            for (a, b) in back.iter().zip(&x) {
                assert!((a - b).norm() < 1e-13, "n = {n}");
            }
        }
    }
}
