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
    /// Of those, how many ended at a bound: held there, not identified, they
    /// count for no degree of freedom.
    pub n_at_bound: usize,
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
    /// Degrees of freedom of the chi-squared test: the extra identified parameters.
    pub df: usize,
    /// The test's p-value.
    pub p_value: f64,
    /// Whether `to` replaced `from` (p-value below `alpha`).
    pub accepted: bool,
}

impl Candidate {
    /// The parameters the data identify: the estimated ones off their bounds.
    fn identified(&self) -> usize {
        self.n_free.saturating_sub(self.n_at_bound)
    }
}

/// Forward selection from the smallest structure, as CTSM-R's: every
/// structure that nests the current one directly (no other candidate between
/// them) is tested against it by the likelihood-ratio test, chi-squared with
/// its own degrees of freedom (the extra identified parameters: a parameter
/// at a bound counts as not identified, so a step that adds only such
/// parameters is never taken); of those that reject the current one at
/// level `alpha`, the one of highest `ln L` replaces it (Bacher and Madsen's
/// rule; the smallest p-value, tried first, took blg_1's TiTm over TiTe on
/// p-values of 1e-145, and so TiTmTe, 28 below TiTeTh), and the search goes
/// on from there; else it stops. Returns the index chosen and every test.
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
        let direct: Vec<usize> = bigger
            .iter()
            .copied()
            .filter(|&i| {
                !bigger
                    .iter()
                    .any(|&j| j != i && candidates[i].nests(&candidates[j]))
            })
            .collect();
        let tests: Vec<(usize, Step)> = direct
            .iter()
            .map(|&i| (i, test(cur, &candidates[i], alpha)))
            .collect();
        let next = tests
            .iter()
            .filter(|(_, step)| step.accepted)
            .max_by(|(a, _), (b, _)| {
                candidates[*a]
                    .log_likelihood
                    .total_cmp(&candidates[*b].log_likelihood)
            })
            .map(|(i, _)| *i);
        steps.extend(tests.into_iter().map(|(_, step)| step));
        match next {
            Some(i) => current = i,
            None => break,
        }
    }
    (Some(current), steps)
}

/// The likelihood-ratio test of `small` against `big`, which nests it.
fn test(small: &Candidate, big: &Candidate, alpha: f64) -> Step {
    let statistic = (2.0 * (big.log_likelihood - small.log_likelihood)).max(0.0);
    let df = big.identified().saturating_sub(small.identified());
    let p_value = if df == 0 {
        1.0
    } else {
        chi_square_survival(statistic, df as f64)
    };
    Step {
        from: small.structure.clone(),
        to: big.structure.clone(),
        statistic,
        df,
        p_value,
        accepted: df > 0 && p_value < alpha,
    }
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
            n_at_bound: 0,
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
        // Ti against TiTe and TiTh, then TiTe against TiTeTh.
        assert_eq!(steps.len(), 3);
        assert_eq!(steps[2].to, "TiTeTh");
        assert!(!steps[2].accepted);
        assert_relative_eq!(steps[2].p_value, chi_square_survival(5.0, 3.0));
        // A failed TiTe is skipped: TiTh is the next step from Ti.
        let mut failed = c.clone();
        failed[1].failed = true;
        let (chosen, steps) = forward_lr(&failed, 0.05);
        assert_eq!(steps[0].to, "TiTh");
        assert_eq!(chosen, Some(3));
    }

    /// Each extension is tested with its own degrees of freedom: +2.5 in lnL
    /// for one parameter (p 0.025) is taken over +3 for four (p 0.2).
    #[test]
    fn each_extension_is_tested_with_its_own_degrees_of_freedom() {
        let c = vec![
            cand("Ti", &["Ti"], 100.0, 6),
            cand("TiTe", &["Ti", "Te"], 102.5, 7),
            cand("TiTh", &["Ti", "Th"], 103.0, 10),
        ];
        let (chosen, steps) = forward_lr(&c, 0.05);
        assert_eq!(chosen, Some(1));
        assert_relative_eq!(steps[0].p_value, chi_square_survival(5.0, 1.0));
        assert_relative_eq!(steps[1].p_value, chi_square_survival(6.0, 4.0));
    }

    /// The case: TiTeThTsAe 0.001 above TiTeThTs with `Ae` at its
    /// bound adds no identified parameter, so the step to it is not taken,
    /// and it is no direct extension of TiTeTh (TiTeThTs lies between).
    #[test]
    fn a_step_adding_only_a_parameter_at_its_bound_is_not_taken() {
        let states = ["Ti", "Te", "Th", "Ts"];
        let mut ts = cand("TiTeThTs", &states, 120.0, 18);
        ts.parameters = vec!["Aw".into()];
        let mut ae = cand("TiTeThTsAe", &states, 120.001, 19);
        ae.parameters = vec!["Aw".into(), "Ae".into()];
        ae.n_at_bound = 1;
        let c = vec![cand("TiTeTh", &states[..3], 100.0, 14), ts, ae];
        let (chosen, steps) = forward_lr(&c, 0.05);
        assert_eq!(chosen, Some(1));
        assert_eq!(steps.len(), 2);
        assert_eq!((steps[1].to.as_str(), steps[1].df), ("TiTeThTsAe", 0));
        assert!(!steps[1].accepted);
    }
}
