//! The trailing mean of a signal over its last `window` samples: the averaged pressure and strain
//! of a run (`run.pressure_window`).
//!
//! The sum is kept as samples come and go, and summed afresh once per window so that round-off
//! cannot accumulate; either way the same samples give the same bits.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

/// A trailing mean.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TrailingMean {
    window: usize,
    samples: VecDeque<f64>,
    sum: f64,
    since_resum: usize,
}

impl TrailingMean {
    /// The mean of the last `window` samples (at least 1).
    pub fn new(window: usize) -> Self {
        let window = window.max(1);
        TrailingMean {
            window,
            samples: VecDeque::with_capacity(window.min(1 << 16)),
            sum: 0.0,
            since_resum: 0,
        }
    }

    /// Takes a sample and returns the mean of the last `window` (of all, while fewer).
    pub fn push(&mut self, sample: f64) -> f64 {
        if self.samples.len() == self.window {
            let oldest = self.samples.pop_front().expect("a full window");
            self.sum -= oldest;
        }
        self.samples.push_back(sample);
        self.sum += sample;
        self.since_resum += 1;
        if self.since_resum == self.window {
            self.sum = self.samples.iter().sum();
            self.since_resum = 0;
        }
        self.mean()
    }

    /// The current mean (0 before any sample).
    pub fn mean(&self) -> f64 {
        if self.samples.is_empty() {
            0.0
        } else {
            self.sum / self.samples.len() as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_the_mean_of_the_last_window() {
        let mut mean = TrailingMean::new(3);
        assert_eq!(mean.push(3.0), 3.0);
        assert_eq!(mean.push(6.0), 4.5);
        assert_eq!(mean.push(0.0), 3.0);
        assert_eq!(mean.push(9.0), 5.0);
        let signal: Vec<f64> = (0..1000).map(|k| ((k * 37) % 101) as f64 * 0.1).collect();
        let mut long = TrailingMean::new(64);
        for (k, &x) in signal.iter().enumerate() {
            let found = long.push(x);
            let from = k.saturating_sub(63);
            let exact = signal[from..=k].iter().sum::<f64>() / (k + 1 - from) as f64;
            assert!((found - exact).abs() <= 1e-12 * exact.abs().max(1.0), "{k}");
        }
    }
}
