//! The filter of the line search: pairs (θ, φ) of infeasibility and barrier objective that
//! a trial point must improve upon in at least one coordinate (Wächter & Biegler 2006, §2.3).

/// A set of forbidden (θ, φ) corners; entries are stored with their margins already applied.
#[derive(Debug, Clone, Default)]
pub(crate) struct Filter {
    entries: Vec<(f64, f64)>,
}

impl Filter {
    /// Whether `(theta, phi)` is acceptable: strictly better than every entry in θ or in φ.
    pub fn acceptable(&self, theta: f64, phi: f64) -> bool {
        self.entries.iter().all(|&(t, p)| theta < t || phi < p)
    }

    /// Adds the corner `(theta, phi)` and drops entries it dominates.
    pub fn add(&mut self, theta: f64, phi: f64) {
        self.entries.retain(|&(t, p)| t < theta || p < phi);
        self.entries.push((theta, phi));
    }

    /// Empties the filter (after a barrier-parameter change).
    pub fn clear(&mut self) {
        self.entries.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominance() {
        let mut f = Filter::default();
        f.add(1.0, 1.0);
        assert!(!f.acceptable(1.0, 1.0));
        assert!(!f.acceptable(2.0, 2.0));
        assert!(f.acceptable(0.5, 3.0));
        assert!(f.acceptable(3.0, 0.5));
        f.add(0.5, 0.5);
        assert!(!f.acceptable(0.9, 0.9));
        assert_eq!(f.entries.len(), 1);
    }
}
