//! The processor features the kernel was compiled to use (`.cargo/config.toml` builds for
//! x86-64-v3) checked against the processor it is loaded on: without them the first wide
//! instruction would kill the interpreter with an illegal-instruction signal, far from any
//! message. The check runs before anything else when the module is imported.

/// Calls `$then!` with the x86-64-v3 features as literals (`is_x86_feature_detected!` takes
/// nothing else).
macro_rules! with_v3_features {
    ($then:ident) => {
        $then!("avx", "avx2", "fma", "bmi1", "bmi2", "lzcnt", "movbe")
    };
}

/// The x86-64-v3 features this build was compiled with (empty for a baseline build and on
/// other architectures).
pub fn compiled_features() -> Vec<&'static str> {
    macro_rules! compiled {
        ($($feature:tt),*) => {
            [$((cfg!(target_feature = $feature), $feature)),*]
        };
    }
    with_v3_features!(compiled).into_iter().filter_map(|(on, feature)| on.then_some(feature)).collect()
}

/// The compiled features this processor lacks.
pub fn missing_features() -> Vec<&'static str> {
    #[cfg(target_arch = "x86_64")]
    {
        macro_rules! missing {
            ($($feature:tt),*) => {
                [$((cfg!(target_feature = $feature) && !std::arch::is_x86_feature_detected!($feature), $feature)),*]
            };
        }
        with_v3_features!(missing).into_iter().filter_map(|(lacking, feature)| lacking.then_some(feature)).collect()
    }
    #[cfg(not(target_arch = "x86_64"))]
    Vec::new()
}
