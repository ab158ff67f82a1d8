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
    w.write_record([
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
    ])
    .expect("in-memory csv");
    for p in &rec.points {
        w.write_record([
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
            p.class.clone(),
            p.max_separation.to_string(),
            p.threshold.to_string(),
            u8::from(p.above_melnikov).to_string(),
            p.stick_fraction.to_string(),
            p.stick_episodes.to_string(),
            p.chaos_type.clone(),
        ])
        .expect("in-memory csv");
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
