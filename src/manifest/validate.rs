//! Range checks of a parsed manifest: every value against what the README and
//! `experiments/manifest.schema.json` allow.

use super::*;

/// A manifest error's text without its path: the field and what is wrong with it.
pub(crate) fn without_path(e: super::ManifestError) -> String {
    match e {
        super::ManifestError::Invalid {
            field,
            value,
            allowed,
            ..
        } => format!("`{field}` = {value} is out of range: {allowed}"),
        super::ManifestError::Field { field, message, .. } => format!("`{field}`: {message}"),
        other => other.to_string(),
    }
}

/// A map's config read back from a record (its JSON text), parsed and checked as a
/// manifest's is, so that a file from elsewhere is refused before anything acts on what it
/// says. The error names the field and its range, without a path.
pub fn recorded_config(text: &str) -> std::result::Result<super::Config, String> {
    let mut de = serde_json::Deserializer::from_str(text);
    let config: super::Config = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| without_path(super::field_error(std::path::Path::new(""), e)))?;
    check_recorded(&config)?;
    Ok(config)
}

fn check_recorded(config: &super::Config) -> std::result::Result<(), String> {
    Manifest {
        path: std::path::PathBuf::new(),
        name: "record".into(),
        title: String::new(),
        description: None,
        config: config.clone(),
    }
    .validate()
    .map_err(without_path)
}

impl Manifest {
    /// Check every value against its allowed range (the README lists them).
    pub fn validate(&self) -> Result<()> {
        let c = &self.config;
        if !valid_name(&self.name) {
            return Err(self.invalid(
                "name",
                format!("{:?}", self.name),
                "1 to 64 characters from A-Z, a-z, 0-9, '-' and '_' (it names the folder reports/<name>/)",
            ));
        }
        check_dynamics(
            &self.path,
            &c.model,
            &c.initial,
            &c.integration,
            &c.wandering,
        )?;
        self.check_grid_and_record()?;
        check_period(&self.path, &c.period)?;
        match &c.indicators {
            Some(ind) => self.check_indicators(ind),
            None => Ok(()),
        }
    }

    /// The grid's axes and size, and the points the record traces.
    fn check_grid_and_record(&self) -> Result<()> {
        const BIG: f64 = 1e6;
        let c = &self.config;
        for (name, axis) in [("v_star", &c.grid.v_star), ("gamma", &c.grid.gamma)] {
            if !(axis.max > 0.0 && axis.max <= BIG) {
                return Err(self.invalid(&format!("grid.{name}.max"), axis.max, "0 < max <= 1e6"));
            }
            if axis.n == 0 || axis.n > MAX_AXIS {
                return Err(self.invalid(
                    &format!("grid.{name}.n"),
                    axis.n,
                    "a whole number from 1 to 100000",
                ));
            }
        }
        let points = c.grid.v_star.n * c.grid.gamma.n;
        if points > MAX_POINTS {
            return Err(self.invalid(
                "grid",
                format!("{} x {} = {points} points", c.grid.v_star.n, c.grid.gamma.n),
                "at most 10^8 points in all (the per-point results alone would not fit in memory)",
            ));
        }
        let r = &c.record;
        if r.decimate == 0 {
            return Err(self.invalid("record.decimate", r.decimate, "a whole number >= 1"));
        }
        for (k, p) in r.points.iter().enumerate() {
            if p[0] == 0 || p[0] > c.grid.v_star.n || p[1] == 0 || p[1] > c.grid.gamma.n {
                return Err(self.invalid(
                    &format!("record.points[{k}]"),
                    format!("[{}, {}]", p[0], p[1]),
                    &format!(
                        "1 <= i <= {} and 1 <= j <= {} (1-based grid nodes)",
                        c.grid.v_star.n, c.grid.gamma.n
                    ),
                ));
            }
        }
        if r.points.len() + r.edge_points > 100_000 {
            return Err(self.invalid(
                "record",
                r.points.len() + r.edge_points,
                "at most 100000 explicit and edge points in all",
            ));
        }
        Ok(())
    }

    /// The indicators' settings: the exponent's renormalisation interval within the observed
    /// window, its threshold and `d0`, the 0-1 test's periods, values of c and threshold.
    fn check_indicators(&self, ind: &crate::indicators::Indicators) -> Result<()> {
        const BIG: f64 = 1e6;
        let finite = |field: &str, x: f64, lo: f64, hi: f64, allowed: &str| -> Result<()> {
            if x.is_finite() && x >= lo && x <= hi {
                Ok(())
            } else {
                Err(self.invalid(field, x, allowed))
            }
        };
        let it = &self.config.integration;
        let window = it.t_end - it.t_transient;
        if let Some(l) = &ind.lyapunov {
            if !(l.every >= it.step && l.every <= window) {
                return Err(self.invalid(
                    "indicators.lyapunov.every",
                    l.every,
                    &format!("step <= every <= t_end - t_transient ({window})"),
                ));
            }
            finite(
                "indicators.lyapunov.threshold",
                l.threshold,
                -BIG,
                BIG,
                "a finite number",
            )?;
            for (k, d) in l.d0.iter().enumerate() {
                finite(
                    &format!("indicators.lyapunov.d0[{k}]"),
                    *d,
                    1e-300,
                    1.0,
                    "0 < d0 <= 1",
                )?;
            }
        }
        if let Some(z) = &ind.zero_one {
            if !(10..=1_000_000).contains(&z.periods) {
                return Err(self.invalid(
                    "indicators.zero_one.periods",
                    z.periods,
                    "10 <= periods <= 1000000 (n_cut = periods / 10)",
                ));
            }
            if !(1..=10_000).contains(&z.c_values) {
                return Err(self.invalid(
                    "indicators.zero_one.c_values",
                    z.c_values,
                    "1 <= c_values <= 10000",
                ));
            }
            finite(
                "indicators.zero_one.threshold",
                z.threshold,
                0.0,
                1.0,
                "0 <= threshold <= 1",
            )?;
        }
        Ok(())
    }
}

/// The checks shared by every kind that integrates: model, initial state, integration and
/// wandering settings, with the field names of the manifest.
pub(crate) fn check_dynamics(
    path: &Path,
    m: &Model,
    initial: &Initial,
    it: &Integration,
    w: &WanderingSpec,
) -> Result<()> {
    let invalid =
        |field: &str, value: &dyn std::fmt::Display, allowed: &str| ManifestError::Invalid {
            path: path.into(),
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        };
    const BIG: f64 = 1e6;
    let finite = |field: &str, x: f64, lo: f64, hi: f64, allowed: &str| -> Result<()> {
        if x.is_finite() && x >= lo && x <= hi {
            Ok(())
        } else {
            Err(invalid(field, &x, allowed))
        }
    };
    finite(
        "model.a",
        m.a,
        f64::MIN_POSITIVE,
        BIG,
        "0 < a <= 1e6 (the double-well potential and the Melnikov threshold need a > 0)",
    )?;
    finite(
        "model.b",
        m.b,
        f64::MIN_POSITIVE,
        BIG,
        "0 < b <= 1e6 (the homoclinic orbit and the Melnikov threshold need b > 0)",
    )?;
    finite(
        "model.alpha",
        m.alpha,
        -BIG,
        BIG,
        "a finite number with |alpha| <= 1e6",
    )?;
    finite(
        "model.beta",
        m.beta,
        -BIG,
        BIG,
        "a finite number with |beta| <= 1e6",
    )?;
    finite("model.t0", m.t0, 0.0, BIG, "0 <= t0 <= 1e6")?;
    finite("model.omega", m.omega, 1e-9, BIG, "0 < omega <= 1e6")?;
    finite("model.epsilon", m.epsilon, 0.0, BIG, "0 <= epsilon <= 1e6")?;
    finite(
        "initial.x",
        initial.x,
        -BIG,
        BIG,
        "a finite number with |x| <= 1e6",
    )?;
    finite(
        "initial.v",
        initial.v,
        -BIG,
        BIG,
        "a finite number with |v| <= 1e6",
    )?;
    finite(
        "integration.t_end",
        it.t_end,
        1e-12,
        1e9,
        "0 < t_end <= 1e9",
    )?;
    if !(it.step > 0.0 && it.step <= it.t_end) {
        return Err(invalid("integration.step", &it.step, "0 < step <= t_end"));
    }
    let steps = (it.t_end / it.step).round();
    if steps > MAX_STEPS {
        return Err(invalid(
                "integration.step",
                &it.step,
                &format!(
                    "t_end / step = {steps:.3e} steps; at most 1e9 (the observed window is kept in memory)"
                ),
            ));
    }
    if !(it.t_transient >= 0.0 && it.t_transient < it.t_end) {
        return Err(invalid(
            "integration.t_transient",
            &it.t_transient,
            &format!("0 <= t_transient < t_end ({})", it.t_end),
        ));
    }
    if !(w.alpha > 0.0 && w.alpha < 2.0) {
        return Err(invalid(
            "wandering.alpha",
            &w.alpha,
            "0 < alpha < 2 (paper §3)",
        ));
    }
    if !(w.delta_rel > 0.0 && w.delta_rel <= 1.0) {
        return Err(invalid(
            "wandering.delta_rel",
            &w.delta_rel,
            "0 < delta_rel <= 1",
        ));
    }
    Ok(())
}

/// `period.p_max` and `period.tolerance`, for a map and every integrating kind.
pub(crate) fn check_period(path: &Path, p: &crate::attractor::PeriodRule) -> Result<()> {
    let invalid = |field: &str, value: String, allowed: &str| ManifestError::Invalid {
        path: path.into(),
        field: field.into(),
        value,
        allowed: allowed.into(),
    };
    if !(1..=64).contains(&p.p_max) {
        return Err(invalid(
            "period.p_max",
            p.p_max.to_string(),
            "a whole number from 1 to 64 (forcing periods)",
        ));
    }
    if !(p.tolerance.is_finite() && p.tolerance > 0.0 && p.tolerance <= 0.5) {
        return Err(invalid(
            "period.tolerance",
            p.tolerance.to_string(),
            "0 < tolerance <= 0.5 (a fraction of the amplitude)",
        ));
    }
    Ok(())
}
