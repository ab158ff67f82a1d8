//! Tests that pin the definitions of the indicators, not only their extremes: where two
//! readings of a definition agree at K = 0 and K = 1 (a mean and a median of K_c, say),
//! these inputs part them. Each was seen to fail on the mutant it names.

mod lyapunov;
mod zero_one;

use crate::common::fig3_problem;
use stickslip::indicators::{self, Indicators, LyapunovSpec, ZeroOneSpec};
use stickslip::integrate::Method;
use stickslip::model::Point;

#[test]
fn k_and_the_exponent_keep_their_bits() {
    // Golden values of this build: any change of formula or operation order (even one that
    // only moves round-off, such as `x + ma` for `x - ma` in the covariance, where the extra
    // term sums to zero) changes them, as it would change every committed report.
    let phi = zero_one::logistic(400);
    let k = indicators::zero_one::k_median(&phi, &indicators::zero_one::c_values(1, 11));
    let p = fig3_problem(60.0, 30.0, Method::Rk4);
    let l = indicators::lyapunov::variational(
        &p,
        Point {
            v_star: 0.11,
            gamma: 0.9,
        },
        1.0,
    )
    .unwrap();
    assert_eq!(k.to_bits(), K_BITS, "K = {k}");
    assert_eq!(l.to_bits(), EXPONENT_BITS, "exponent = {l}");
}

const K_BITS: u64 = 0x3fef_ee2d_786b_eac9;
const EXPONENT_BITS: u64 = 0x3fdc_c504_8cd7_ba2a;

/// An indicator asked for with an empty object gets the defaults docs/indicators.md gives.
#[test]
fn an_indicator_left_empty_gets_the_documented_defaults() {
    let i: Indicators = serde_json::from_str(r#"{"lyapunov": {}, "zero_one": {}}"#).unwrap();
    assert_eq!(
        i.lyapunov,
        Some(LyapunovSpec {
            every: 1.0,
            threshold: 0.02,
            d0: [1e-8, 1e-4],
        })
    );
    assert_eq!(
        i.zero_one,
        Some(ZeroOneSpec {
            periods: 1000,
            c_values: 100,
            seed: 1,
            threshold: 0.5,
        })
    );
    let none: Indicators = serde_json::from_str("{}").unwrap();
    assert_eq!((none.lyapunov, none.zero_one), (None, None));

    // The manifest schema gives the same defaults.
    let schema: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(crate::common::root().join("experiments/manifest.schema.json"))
            .unwrap(),
    )
    .unwrap();
    let mut from_schema = serde_json::Map::new();
    for name in ["lyapunov", "zero_one"] {
        let keys = schema["properties"]["indicators"]["properties"][name]["properties"]
            .as_object()
            .unwrap();
        let defaults: serde_json::Map<_, _> = keys
            .iter()
            .map(|(k, v)| (k.clone(), v["default"].clone()))
            .collect();
        from_schema.insert(name.into(), defaults.into());
    }
    let from_schema: Indicators = serde_json::from_value(from_schema.into()).unwrap();
    assert_eq!(from_schema, i);
}
