//! The chaos map as CSV: one row per point (`map.csv`) and as a matrix (`grid.csv`).

use super::coord;
use crate::record::Recorded;

fn writer() -> ::csv::Writer<Vec<u8>> {
    ::csv::WriterBuilder::new()
        .terminator(::csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new())
}

/// `map.csv`: one row per grid point in id order (gamma-major, then v_star).
pub fn map(rec: &Recorded) -> Vec<u8> {
    let mut w = writer();
    let ind = rec.config.indicators;
    let lyap = ind.and_then(|i| i.lyapunov).is_some();
    let two = lyap && rec.config.method() == crate::integrate::Method::Rk4;
    let k01 = ind.and_then(|i| i.zero_one).is_some();
    let mut extra: Vec<&str> = Vec::new();
    if lyap {
        extra.extend(["lyapunov", "lyapunov_chaotic"]);
    }
    if two {
        extra.extend([
            "lyapunov_d0_small",
            "lyapunov_d0_large",
            "lyapunov_d0_ratio",
        ]);
    }
    if k01 {
        extra.extend(["k01", "k01_chaotic"]);
    }
    let num = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
    let flag = |x: Option<bool>| x.map(|b| u8::from(b).to_string()).unwrap_or_default();
    let header = [
        "i",
        "j",
        "v_star",
        "gamma",
        "amplitude",
        "t_star",
        "chaotic",
        "gamma_melnikov",
        "class",
        "max_separation",
        "threshold",
        "above_melnikov",
        "stick_fraction",
        "stick_episodes",
        "chaos_type",
        "period",
    ];
    w.write_record(header.iter().chain(&extra))
        .expect("in-memory csv");
    for p in &rec.points {
        let mut row = vec![
            p.i.to_string(),
            p.j.to_string(),
            coord(p.v_star),
            coord(p.gamma),
            p.amplitude.to_string(),
            if p.diverged {
                p.t_star.to_string()
            } else {
                String::new()
            },
            u8::from(p.chaotic).to_string(),
            p.gamma_melnikov.to_string(),
            p.class.to_string(),
            p.max_separation.to_string(),
            p.threshold.to_string(),
            u8::from(p.above_melnikov).to_string(),
            p.stick_fraction.to_string(),
            p.stick_episodes.to_string(),
            p.chaos_type.as_str().to_string(),
            p.period.to_string(),
        ];
        if lyap {
            row.push(num(p.lyapunov));
            row.push(flag(p.lyapunov_chaotic));
        }
        if two {
            row.push(num(p.lyapunov_d0_small));
            row.push(num(p.lyapunov_d0_large));
            let ratio = p
                .lyapunov_d0_small
                .zip(p.lyapunov_d0_large)
                .filter(|(s, _)| *s > 0.0)
                .map(|(s, l)| l / s);
            row.push(num(ratio));
        }
        if k01 {
            row.push(num(p.k01));
            row.push(flag(p.k01_chaotic));
        }
        w.write_record(&row).expect("in-memory csv");
    }
    w.into_inner().expect("in-memory csv")
}

/// `grid.csv`: the map as a person reads the figure, one row per gamma from high to low,
/// one column per v_star; 1 chaotic, 0 regular, 2 unbounded.
pub fn grid(rec: &Recorded) -> Vec<u8> {
    let g = rec.config.grid();
    let mut w = writer();
    let mut header = vec!["gamma\\v_star".to_string()];
    header.extend((1..=g.v_star.n).map(|i| coord(g.v_star.value(i))));
    w.write_record(&header).expect("in-memory csv");
    for j in (1..=g.gamma.n).rev() {
        let mut row = vec![coord(g.gamma.value(j))];
        row.extend((1..=g.v_star.n).map(|i| rec.points[g.id(i, j)].class_id.to_string()));
        w.write_record(&row).expect("in-memory csv");
    }
    w.into_inner().expect("in-memory csv")
}

/// The Melnikov threshold table printed by `stickslip melnikov`:
/// `v_star,gamma_c,gamma_c_quadrature,difference`, shortest round-trip decimals.
pub fn melnikov(rows: &[crate::melnikov::Row]) -> Vec<u8> {
    let mut w = writer();
    w.write_record(["v_star", "gamma_c", "gamma_c_quadrature", "difference"])
        .expect("in-memory csv");
    for r in rows {
        w.write_record([
            coord(r.v_star),
            r.gamma_c.to_string(),
            r.gamma_c_quadrature.to_string(),
            format!("{:e}", r.difference()),
        ])
        .expect("in-memory csv");
    }
    w.into_inner().expect("in-memory csv")
}
