//! The rows a fit trains on and the rows it is scored on, as both front ends
//! ask for them: by default the first and the second half; with one window
//! given, the other is the rest after it (or before it); never overlapping;
//! and a validation window long enough for the scores `fsid validate` takes
//! on it, whether it was given or is the default half, so that `fit` and
//! `validate` refuse the same short record the same way.

use std::ops::Range;

use identify::building::Windows;

use crate::AppError;

/// Lags of the residual autocorrelation `validate` shows.
pub const ACF_LAGS: usize = 48;

/// The fewest measured samples a validation window may hold: the residual
/// autocorrelation is drawn over [`ACF_LAGS`] lags and needs more samples than lags.
pub const MIN_VALIDATION_SAMPLES: usize = ACF_LAGS + 1;

/// The windows asked for, as rows of the data.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowRequest {
    /// Rows of the data.
    pub rows: usize,
    /// The training rows given, if any.
    pub train: Option<Range<usize>>,
    /// The validation rows given, if any.
    pub validate: Option<Range<usize>>,
    /// Fit on the whole record (or the training rows alone), scored in-sample.
    pub whole: bool,
    /// The training window as its user wrote it (`--train 0..86400`,
    /// `train (0, 86400)`), for messages.
    pub train_label: String,
    /// The validation window as its user wrote it.
    pub validate_label: String,
}

/// The windows of `request`, checked: one line naming the window given.
pub fn resolve(request: &WindowRequest) -> Result<Windows, AppError> {
    let n = request.rows;
    if request.whole {
        let train = request.train.clone().unwrap_or(0..n);
        check_train(&train, n, &request.train_label)?;
        return Ok(Windows {
            train,
            validate: None,
        });
    }
    let rest = |w: &Range<usize>, label: &str| -> Result<Range<usize>, AppError> {
        if w.end < n {
            Ok(w.end..n)
        } else if w.start > 0 {
            Ok(0..w.start)
        } else {
            Err(AppError::Data(format!(
                "{label} covers all the data: give the other window too"
            )))
        }
    };
    let (train, validate) = match (&request.train, &request.validate) {
        (None, None) => (0..n / 2, n / 2..n),
        (Some(t), None) => (t.clone(), rest(t, &request.train_label)?),
        (None, Some(v)) => (rest(v, &request.validate_label)?, v.clone()),
        (Some(t), Some(v)) => (t.clone(), v.clone()),
    };
    check_train(&train, n, &request.train_label)?;
    if validate.start < train.end && train.start < validate.end {
        return Err(AppError::Argument(
            "the validation window overlaps the training window: validate on data the fit has not seen".into(),
        ));
    }
    check_validation_rows(request, &validate)?;
    Ok(Windows {
        train,
        validate: Some(validate),
    })
}

fn check_train(train: &Range<usize>, n: usize, label: &str) -> Result<(), AppError> {
    if train.is_empty() || train.end > n {
        return Err(AppError::Argument(format!(
            "{label}: no rows in the window"
        )));
    }
    Ok(())
}

/// A validation window of at least the samples validate's scores need (the
/// residuals' autocorrelation over its lags), given or by default.
fn check_validation_rows(request: &WindowRequest, v: &Range<usize>) -> Result<(), AppError> {
    let least = MIN_VALIDATION_SAMPLES;
    if v.len() >= least {
        return Ok(());
    }
    Err(AppError::Data(match &request.validate {
        Some(_) => format!(
            "{} holds {} samples, at least {least} needed for the validation scores; give a longer window",
            request.validate_label,
            v.len()
        ),
        None => format!(
            "the validation window ({}) holds {} samples, at least {least} needed for the validation scores: too little data; give a longer record, or fit on the whole record",
            if request.train.is_some() {
                "the rows beside the training window"
            } else {
                "the second half"
            },
            v.len()
        ),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(rows: usize) -> WindowRequest {
        WindowRequest {
            rows,
            train: None,
            validate: None,
            whole: false,
            train_label: "train".into(),
            validate_label: "validate".into(),
        }
    }

    #[test]
    fn the_default_is_the_halves_and_one_window_leaves_the_rest() {
        let w = resolve(&request(200)).unwrap();
        assert_eq!((w.train, w.validate), (0..100, Some(100..200)));
        let w = resolve(&WindowRequest {
            train: Some(100..200),
            ..request(200)
        })
        .unwrap();
        assert_eq!((w.train, w.validate), (100..200, Some(0..100)));
        let w = resolve(&WindowRequest {
            whole: true,
            ..request(200)
        })
        .unwrap();
        assert_eq!((w.train, w.validate), (0..200, None));
    }

    /// 60 rows: a second half of 30, under the 49 validate needs.
    #[test]
    fn a_record_too_short_for_its_validation_half_is_refused() {
        let e = resolve(&request(60)).unwrap_err().to_string();
        assert!(
            e.contains("(the second half) holds 30 samples, at least 49"),
            "{e}"
        );
        let e = resolve(&WindowRequest {
            train: Some(0..100),
            validate: Some(100..110),
            validate_label: "--validate 9000..9900".into(),
            ..request(200)
        })
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("--validate 9000..9900 holds 10 samples"),
            "{e}"
        );
        let e = resolve(&WindowRequest {
            train: Some(0..100),
            validate: Some(50..150),
            ..request(200)
        })
        .unwrap_err();
        assert!(matches!(e, AppError::Argument(_)));
    }
}
