//! Digital controller timing: the sample clock, the gap sensor's seeded noise and its
//! quantisation.
//!
//! Noise is a pure function of `(seed, stream, sample number)` (a counter-based generator:
//! SplitMix64 and Box–Muller), so a run gives the same noise bit for bit whatever the
//! integrator does between samples, and two magnets (streams) get independent noise.

/// The timing of a sampled controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Sample period `T` [s], > 0. Samples are taken at `t = k T`, `k = 0, 1, …`.
    pub period: f64,
    /// Whether the output computed at a sample is applied one sample later (a one-sample
    /// computational delay), else at once. Either way it is held until the next update
    /// (zero-order hold).
    pub delay: bool,
    /// Standard deviation of the gap sensor's white noise [m], ≥ 0; default 0.
    pub noise_std: f64,
    /// Gap quantisation step [m], ≥ 0 (0: none); default 0.
    pub quantum: f64,
    /// Seed of the noise.
    pub seed: u64,
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform number in (0, 1) from 53 random bits.
fn unit(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

impl Sampling {
    /// A standard normal number for sample `k` of `stream`.
    pub fn normal(&self, k: u64, stream: u64) -> f64 {
        let base = splitmix64(self.seed ^ splitmix64(stream.wrapping_mul(0xD6E8_FEB8_6659_FD93)));
        let a = splitmix64(base ^ k.wrapping_mul(2));
        let b = splitmix64(a ^ base.rotate_left(17) ^ k);
        let (u1, u2) = (unit(a), unit(b));
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// The gap the controller reads at sample `k` [m]: the true gap plus noise, quantised.
    pub fn measure_gap(&self, gap: f64, k: u64, stream: u64) -> f64 {
        let mut g = gap;
        if self.noise_std > 0.0 {
            g += self.noise_std * self.normal(k, stream);
        }
        if self.quantum > 0.0 {
            g = (g / self.quantum).round() * self.quantum;
        }
        g
    }

    /// The sample number of an instant `t` [s] within a small tolerance of `k T`, if any.
    pub fn sample_number(&self, t: f64) -> Option<u64> {
        sample_number(self.period, t)
    }

    /// The first sample instant after `t` [s] (strictly, beyond the tolerance of
    /// [`Sampling::sample_number`]).
    pub fn next_after(&self, t: f64) -> f64 {
        next_instant(self.period, t)
    }
}

/// The number `k` of the instant `k·period` within a small tolerance of `t` [s], if any.
pub fn sample_number(period: f64, t: f64) -> Option<u64> {
    let k = (t / period).round();
    let tolerance = 1e-9 * period + 1e-14 * t.abs();
    (k >= 0.0 && (t - k * period).abs() <= tolerance).then_some(k as u64)
}

/// The first instant `k·period` after `t` [s] (strictly, beyond the tolerance of
/// [`sample_number`]).
pub fn next_instant(period: f64, t: f64) -> f64 {
    let mut k = (t / period).floor() + 1.0;
    if sample_number(period, t).is_some() {
        k = k.max((t / period).round() + 1.0);
    }
    k * period
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sampling() -> Sampling {
        Sampling {
            period: 2e-4,
            delay: false,
            noise_std: 1.0,
            quantum: 0.0,
            seed: 42,
        }
    }

    #[test]
    fn noise_is_standard_normal_and_reproducible() {
        let s = sampling();
        let n = 200_000u64;
        let xs: Vec<f64> = (0..n).map(|k| s.normal(k, 3)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "variance {var}");
        assert_eq!(s.normal(17, 3), s.normal(17, 3));
        // Another stream is independent: correlation near zero.
        let cov = (0..n).map(|k| s.normal(k, 3) * s.normal(k, 4)).sum::<f64>() / n as f64;
        assert!(cov.abs() < 0.01, "cross-correlation {cov}");
    }

    #[test]
    fn quantisation_rounds_to_the_step() {
        let s = Sampling {
            noise_std: 0.0,
            quantum: 1e-5,
            ..sampling()
        };
        assert!((s.measure_gap(3.004e-3, 0, 0) - 3.0e-3).abs() < 1e-15);
        assert!((s.measure_gap(3.006e-3, 0, 0) - 3.01e-3).abs() < 1e-15);
    }

    #[test]
    fn clock_finds_instants() {
        let s = sampling();
        assert_eq!(s.sample_number(0.0), Some(0));
        assert_eq!(s.sample_number(5.0 * 2e-4), Some(5));
        assert_eq!(s.sample_number(1.5 * 2e-4), None);
        assert!((s.next_after(0.0) - 2e-4).abs() < 1e-18);
        assert!((s.next_after(5.0 * 2e-4) - 6.0 * 2e-4).abs() < 1e-15);
        assert!((s.next_after(5.5 * 2e-4) - 6.0 * 2e-4).abs() < 1e-15);
    }
}
