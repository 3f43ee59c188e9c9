//! What the reports share of statistics.

/// The median of the finite values (the mean of the two middle ones for an even count, so
/// two pairs' ratio is their mean, not the larger), or `None` when there are none.
pub(crate) fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn the_median_is_the_middle_value_or_the_mean_of_the_two_middle_ones() {
        assert_eq!(median(vec![]), None);
        assert_eq!(median(vec![f64::NAN]), None);
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        // Two pairs of a sweep, 1.64x and 2.38x: their median is their mean, not the larger.
        assert_eq!(median(vec![2.38, 1.64]), Some(2.01));
        assert_eq!(median(vec![4.0, f64::INFINITY, 1.0, 3.0, 2.0]), Some(2.5));
    }
}
