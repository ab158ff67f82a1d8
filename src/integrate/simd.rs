//! Which instruction set the lane kernels run on: AVX-512, AVX2 or the baseline of the
//! target. Each lane does the scalar formula's IEEE operations in order and nothing
//! contracts to a fused multiply-add, so every path gives the same bits; only the speed
//! differs. The best path the CPU has is used unless [`force`] chose another (the CLI
//! does so from `STICKSLIP_SIMD`), so that a test and a user can check that.

use std::sync::atomic::{AtomicU8, Ordering};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimdPath {
    Avx512,
    Avx2,
    Baseline,
}

impl SimdPath {
    pub const NAMES: [&'static str; 3] = ["avx512", "avx2", "baseline"];

    pub fn parse(name: &str) -> Option<SimdPath> {
        match name {
            "avx512" => Some(SimdPath::Avx512),
            "avx2" => Some(SimdPath::Avx2),
            "baseline" => Some(SimdPath::Baseline),
            _ => None,
        }
    }

    pub fn as_str(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Whether this CPU can run the path.
    pub fn supported(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512dq")
            }
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            SimdPath::Baseline => true,
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }

    /// The fastest path this CPU supports.
    pub fn best() -> SimdPath {
        [SimdPath::Avx512, SimdPath::Avx2]
            .into_iter()
            .find(|p| p.supported())
            .unwrap_or(SimdPath::Baseline)
    }
}

const UNSET: u8 = u8::MAX;
static FORCED: AtomicU8 = AtomicU8::new(UNSET);

/// Run every later kernel call on `path`; refused (with the reason) when the CPU lacks it.
pub fn force(path: SimdPath) -> Result<(), String> {
    if !path.supported() {
        return Err(format!(
            "this CPU cannot run the {} path (it supports {})",
            path.as_str(),
            SimdPath::NAMES
                .iter()
                .filter(|n| SimdPath::parse(n).is_some_and(SimdPath::supported))
                .copied()
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    FORCED.store(path as u8, Ordering::Relaxed);
    Ok(())
}

/// The path the kernels use now.
pub fn current() -> SimdPath {
    match FORCED.load(Ordering::Relaxed) {
        0 => SimdPath::Avx512,
        1 => SimdPath::Avx2,
        2 => SimdPath::Baseline,
        _ => SimdPath::best(),
    }
}

/// How many lanes the exact stick's per-step check takes or skips together on each path
/// (`EventLanes`' second parameter): one vector register of `f64` on AVX-512 and AVX2, two
/// on the baseline's SSE2. A group of 4 on AVX-512 took half a register and a branch per
/// group, and fig3-event's grid ran about 8% slower on that path. A group of 8 on AVX2 runs
/// within 1% of the instructions of 4 (`make bench-ir`), on the baseline 2.2% more, and a
/// group of 2 there 1.6% more.
pub const STICK_GROUP_AVX512: usize = 8;
pub const STICK_GROUP_AVX2: usize = 4;
pub const STICK_GROUP_BASELINE: usize = 4;

/// Define `$name` as `$body` (a generic `#[inline(always)]` kernel, whose const parameter
/// is the path's [`STICK_GROUP_AVX512`], [`STICK_GROUP_AVX2`] or [`STICK_GROUP_BASELINE`])
/// compiled once per instruction set and dispatched on [`current`].
#[macro_export]
#[doc(hidden)]
macro_rules! simd_dispatch {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),*) -> $ret:ty => $body:ident) => {
        $(#[$m])*
        $vis fn $name($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f,avx512dq")]
            fn avx512($($arg: $ty),*) -> $ret {
                $body::<{ $crate::integrate::simd::STICK_GROUP_AVX512 }>($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            fn avx2($($arg: $ty),*) -> $ret {
                $body::<{ $crate::integrate::simd::STICK_GROUP_AVX2 }>($($arg),*)
            }
            match $crate::integrate::simd::current() {
                // SAFETY: `force` and `best` only choose a path the CPU supports.
                #[cfg(target_arch = "x86_64")]
                $crate::integrate::simd::SimdPath::Avx512 => unsafe { avx512($($arg),*) },
                #[cfg(target_arch = "x86_64")]
                $crate::integrate::simd::SimdPath::Avx2 => unsafe { avx2($($arg),*) },
                _ => $body::<{ $crate::integrate::simd::STICK_GROUP_BASELINE }>($($arg),*),
            }
        }
    };
}
