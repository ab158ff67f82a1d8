//! The pieces every kind report's `report.md` starts with. They live below the dispatcher
//! (`figure.rs`) and the kind reports alike, so that the kinds never call back into it.

use super::coord;
use crate::experiment::{Figure, Kind};

/// The top of a kind's `report.md`: title, description and figure.
pub fn heading(fig: &Figure<impl Kind>, svg_name: &str) -> String {
    let mut o = format!("# {}\n\n", fig.title);
    if let Some(d) = &fig.description {
        o.push_str(&format!("{d}\n\n"));
    }
    o.push_str(&format!("![{}]({svg_name})\n\n", fig.name));
    o
}

/// "`method`, step h, observed window t in [t_transient, t_end]".
pub fn settings(it: &crate::manifest::Integration) -> String {
    format!(
        "`{}`, step {}, observed window t in [{}, {}]",
        it.method,
        coord(it.step),
        coord(it.t_transient),
        coord(it.t_end)
    )
}
