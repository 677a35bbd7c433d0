//! Choosing a structure from the fits on one record, without a validation
//! window: forward selection by likelihood-ratio tests along the nesting
//! (Bacher & Madsen 2011; Leprince et al. 2022), or the lowest BIC.

use crate::diagnostics::chi_square_survival;

/// What the selection needs of one fitted structure.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The structure's name.
    pub structure: String,
    /// The states, by which nesting is decided.
    pub states: Vec<String>,
    /// The network parameters, which decide it between structures of the same states.
    pub parameters: Vec<String>,
    /// Its maximised `ln L`.
    pub log_likelihood: f64,
    /// Estimated parameters.
    pub n_free: usize,
    /// Its BIC, `k ln n - 2 ln L`.
    pub bic: f64,
    /// The estimation failed: not a candidate.
    pub failed: bool,
}

impl Candidate {
    /// As [`crate::nesting::nests`]: more states, or the same and more parameters.
    fn nests(&self, small: &Candidate) -> bool {
        let holds = small.states.iter().all(|s| self.states.contains(s));
        let more_parameters = self.parameters.len() > small.parameters.len()
            && small.parameters.iter().all(|p| self.parameters.contains(p));
        holds
            && (self.states.len() > small.states.len()
                || (self.states.len() == small.states.len() && more_parameters))
    }
}

/// One step of the forward selection, for the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The current structure, tested.
    pub from: String,
    /// The larger structure it is tested against.
    pub to: String,
    /// `2 (ln L_to - ln L_from)`.
    pub statistic: f64,
    /// Degrees of freedom of the chi-squared test: the extra parameters.
    pub df: usize,
    /// The test's p-value.
    pub p_value: f64,
    /// Whether `to` replaced `from` (p-value below `alpha`).
    pub accepted: bool,
}

/// Forward selection from the smallest structure: among the structures that
/// nest the current one with the fewest extra states, the one of highest
/// `ln L` replaces it if the likelihood-ratio test rejects the current one at
/// level `alpha` (chi-squared with as many degrees of freedom as extra
/// parameters); else the search stops. Returns the index chosen and the steps.
pub fn forward_lr(candidates: &[Candidate], alpha: f64) -> (Option<usize>, Vec<Step>) {
    let ok: Vec<usize> = (0..candidates.len())
        .filter(|&i| !candidates[i].failed)
        .collect();
    let Some(mut current) = ok
        .iter()
        .copied()
        .min_by_key(|&i| (candidates[i].states.len(), candidates[i].n_free))
    else {
        return (None, Vec::new());
    };
    let mut steps = Vec::new();
    loop {
        let cur = &candidates[current];
        let bigger: Vec<usize> = ok
            .iter()
            .copied()
            .filter(|&i| candidates[i].nests(cur))
            .collect();
        let Some(size) = bigger.iter().map(|&i| candidates[i].states.len()).min() else {
            break;
        };
        let next = bigger
            .into_iter()
            .filter(|&i| candidates[i].states.len() == size)
            .max_by(|&a, &b| {
                candidates[a]
                    .log_likelihood
                    .total_cmp(&candidates[b].log_likelihood)
            })
            .expect("one of that size");
        let nxt = &candidates[next];
        let statistic = (2.0 * (nxt.log_likelihood - cur.log_likelihood)).max(0.0);
        let df = nxt.n_free.saturating_sub(cur.n_free).max(1);
        let p_value = chi_square_survival(statistic, df as f64);
        let accepted = p_value < alpha;
        steps.push(Step {
            from: cur.structure.clone(),
            to: nxt.structure.clone(),
            statistic,
            df,
            p_value,
            accepted,
        });
        if !accepted {
            break;
        }
        current = next;
    }
    (Some(current), steps)
}

/// The candidate of lowest BIC among those that did not fail.
pub fn min_bic(candidates: &[Candidate]) -> Option<usize> {
    (0..candidates.len())
        .filter(|&i| !candidates[i].failed)
        .min_by(|&a, &b| candidates[a].bic.total_cmp(&candidates[b].bic))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn cand(name: &str, states: &[&str], ll: f64, k: usize) -> Candidate {
        Candidate {
            structure: name.into(),
            states: states.iter().map(|s| s.to_string()).collect(),
            parameters: Vec::new(),
            log_likelihood: ll,
            n_free: k,
            bic: -2.0 * ll + k as f64 * 1000f64.ln(),
            failed: false,
        }
    }

    #[test]
    fn forward_selection_climbs_while_the_test_rejects() {
        let c = vec![
            cand("Ti", &["Ti"], 100.0, 6),
            cand("TiTe", &["Ti", "Te"], 150.0, 9),
            cand("TiTh", &["Ti", "Th"], 120.0, 9),
            // +2.5 in lnL for 3 parameters: statistic 5, p = 0.17, not significant.
            cand("TiTeTh", &["Ti", "Te", "Th"], 152.5, 12),
        ];
        let (chosen, steps) = forward_lr(&c, 0.05);
        assert_eq!(chosen, Some(1));
        assert_eq!(steps.len(), 2);
        assert_eq!(steps[1].to, "TiTeTh");
        assert!(!steps[1].accepted);
        assert_relative_eq!(steps[1].p_value, chi_square_survival(5.0, 3.0));
        // A failed TiTe is skipped: TiTh is the next step from Ti.
        let mut failed = c.clone();
        failed[1].failed = true;
        let (chosen, steps) = forward_lr(&failed, 0.05);
        assert_eq!(steps[0].to, "TiTh");
        assert_eq!(chosen, Some(3));
    }
}
