//! Ordinary least squares for a straight line, with standard errors.

/// The fit `y = a + b x` with the standard errors from the residual variance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Intercept a.
    pub intercept: f64,
    /// Slope b.
    pub slope: f64,
    /// Standard error of a.
    pub intercept_stderr: f64,
    /// Standard error of b.
    pub slope_stderr: f64,
    /// Correlation of a and b.
    pub correlation: f64,
    /// Residual standard deviation.
    pub sigma: f64,
    /// Number of points.
    pub n: usize,
}

/// Least-squares line through `(x, y)`; None with fewer than 3 points or
/// no spread in x.
pub fn fit(x: &[f64], y: &[f64]) -> Option<Line> {
    let n = x.len();
    if n < 3 || y.len() != n {
        return None;
    }
    let nf = n as f64;
    let mx = x.iter().sum::<f64>() / nf;
    let my = y.iter().sum::<f64>() / nf;
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ss: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    let s2 = ss / (nf - 2.0);
    let var_b = s2 / sxx;
    let var_a = s2 * (1.0 / nf + mx * mx / sxx);
    let cov = -mx * s2 / sxx;
    let corr = if var_a > 0.0 && var_b > 0.0 {
        cov / (var_a * var_b).sqrt()
    } else {
        0.0
    };
    Some(Line {
        intercept,
        slope,
        intercept_stderr: var_a.sqrt(),
        slope_stderr: var_b.sqrt(),
        correlation: corr,
        sigma: s2.sqrt(),
        n,
    })
}

/// Least-squares parabola `y = a + b x + c x^2`; returns `(a, b, c)`, None
/// with fewer than 4 points or a singular system.
pub fn fit_quadratic(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let n = x.len();
    if n < 4 || y.len() != n {
        return None;
    }
    // centre and scale x for conditioning
    let mx = x.iter().sum::<f64>() / n as f64;
    let sx = (x.iter().map(|v| (v - mx).powi(2)).sum::<f64>() / n as f64).sqrt();
    if sx <= 0.0 {
        return None;
    }
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (&xi, &yi) in x.iter().zip(y) {
        let u = (xi - mx) / sx;
        let p = [1.0, u, u * u];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += p[i] * p[j];
            }
            r[i] += p[i] * yi;
        }
    }
    let mv: Vec<Vec<f64>> = m.iter().map(|row| row.to_vec()).collect();
    let q = crate::lm::solve_dense(&mv, &r)?;
    // back to x: y = q0 + q1 u + q2 u^2, u = (x - mx)/sx
    let c = q[2] / (sx * sx);
    let b = q[1] / sx - 2.0 * c * mx;
    let a = q[0] - q[1] * mx / sx + q[2] * mx * mx / (sx * sx);
    Some((a, b, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_line_and_its_errors() {
        let x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|v| 2.0 - 0.5 * v + if (*v as i32) % 2 == 0 { 0.1 } else { -0.1 })
            .collect();
        let l = fit(&x, &y).unwrap();
        assert!((l.slope + 0.5).abs() < 0.03 && (l.intercept - 2.0).abs() < 0.15);
        assert!(l.slope_stderr > 0.0 && l.slope_stderr < 0.05);
        assert!(fit(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]).is_none());
        let (a, b, c) = fit_quadratic(
            &x,
            &x.iter()
                .map(|v| 1.0 - 2.0 * v + 0.25 * v * v)
                .collect::<Vec<_>>(),
        )
        .unwrap();
        assert!((a - 1.0).abs() < 1e-9 && (b + 2.0).abs() < 1e-9 && (c - 0.25).abs() < 1e-9);
    }
}
