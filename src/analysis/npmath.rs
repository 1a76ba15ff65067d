//! numpy's float reductions, reproduced so that means and standard deviations agree with the
//! reference to the last bit where the inputs do.
//!
//! `np.sum` on a contiguous float64 array uses pairwise summation: fewer than 8 values are
//! added in order; up to 128 values are added in eight interleaved partial sums combined as
//! `((r0+r1)+(r2+r3)) + ((r4+r5)+(r6+r7))` plus the remainder; longer arrays are split in two
//! (the first half rounded down to a multiple of 8) and summed recursively.
//! `np.mean = sum/n`; `np.std = sqrt(sum((x − mean)²)/n)` (population, ddof 0).

const BLOCK: usize = 128;

/// numpy's pairwise sum.
pub fn pairwise_sum(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        a.iter().fold(0.0, |acc, &v| acc + v)
    } else if n <= BLOCK {
        let mut r = [0.0; 8];
        r.copy_from_slice(&a[..8]);
        let full = n - n % 8;
        for chunk in a[8..full].chunks_exact(8) {
            for (acc, v) in r.iter_mut().zip(chunk) {
                *acc += v;
            }
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for v in &a[full..] {
            res += v;
        }
        res
    } else {
        let mut half = n / 2;
        half -= half % 8;
        pairwise_sum(&a[..half]) + pairwise_sum(&a[half..])
    }
}

/// `np.mean` (NaN for an empty slice, as numpy).
pub fn mean(a: &[f64]) -> f64 {
    pairwise_sum(a) / a.len() as f64
}

/// `np.std` with ddof 0.
pub fn std_pop(a: &[f64]) -> f64 {
    let m = mean(a);
    let sq: Vec<f64> = a.iter().map(|v| (v - m) * (v - m)).collect();
    (pairwise_sum(&sq) / a.len() as f64).sqrt()
}

/// `np.std(np.diff(a))` (NaN for fewer than two values).
pub fn diff_std(a: &[f64]) -> f64 {
    let d: Vec<f64> = a.windows(2).map(|w| w[1] - w[0]).collect();
    std_pop(&d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_exactly_like_the_blocks() {
        let v: Vec<f64> = (0..300).map(|i| 0.1 * f64::from(i)).collect();
        let exact: f64 = (0..300).map(f64::from).sum::<f64>() * 0.1;
        assert!((pairwise_sum(&v) - exact).abs() < 1e-9);
        assert_eq!(pairwise_sum(&[1.0, 2.0, 3.0]), 6.0);
        assert!(mean(&[]).is_nan());
    }

    #[test]
    fn population_std() {
        assert_eq!(std_pop(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]), 2.0);
        // diffs [1, 3]: mean 2, std 1
        assert_eq!(diff_std(&[0.0, 1.0, 4.0]), 1.0);
        assert!(diff_std(&[1.0]).is_nan());
    }
}
