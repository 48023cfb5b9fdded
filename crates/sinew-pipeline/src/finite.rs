//! A non-finite result is a failure, not "ok": checks of stage outputs
//! before they are written or summarised.

use sinew_io::storage::StorageTable;

/// The first non-finite cell of `table` (time column included), as an
/// error naming the stage, the time and the column.
pub fn check_table(stage: &str, table: &StorageTable) -> Result<(), String> {
    for (i, row) in table.data.iter().enumerate() {
        let t = table.time_s.get(i).copied().unwrap_or(f64::NAN);
        if !t.is_finite() {
            return Err(format!("{stage}: row {} has a non-finite time ({t})", i + 1));
        }
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            let n_bad: usize = table.data.iter().map(|r| r.iter().filter(|v| !v.is_finite()).count()).sum();
            return Err(format!(
                "{stage}: non-finite result {} in column '{}' at t = {t} s ({n_bad} non-finite value(s) in all); check the inputs (model masses and inertias, coordinates, ground reactions)",
                row[j],
                table.labels.get(j).map(String::as_str).unwrap_or("?")
            ));
        }
    }
    Ok(())
}

/// Largest absolute value, NaN if any value is NaN (`f64::max` would drop
/// it and report the peak of the rest).
pub fn peak_abs(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut peak = 0.0f64;
    for v in values {
        if v.is_nan() {
            return f64::NAN;
        }
        peak = peak.max(v.abs());
    }
    peak
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_never_dropped() {
        assert!(peak_abs([1.0, f64::NAN, 3.0]).is_nan());
        assert_eq!(peak_abs([1.0, -4.0, 3.0]), 4.0);
        assert_eq!([1.0, f64::NAN, 3.0f64].iter().fold(0.0f64, |a, b| a.max(*b)), 3.0, "what f64::max does");
        let t = StorageTable::new("x", false, vec!["a".into(), "b".into()], vec![0.0, 0.1], vec![vec![1.0, 2.0], vec![3.0, f64::INFINITY]]);
        let e = check_table("ID", &t).unwrap_err();
        assert!(e.contains("'b'") && e.contains("t = 0.1"), "{e}");
    }
}
