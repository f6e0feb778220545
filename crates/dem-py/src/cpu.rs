//! The processor features the kernel was compiled to use (`.cargo/config.toml` builds for
//! x86-64-v3) checked against the processor it is loaded on: without them the first wide
//! instruction would kill the interpreter with an illegal-instruction signal, far from any
//! message. The check runs before anything else when the module is imported.

/// The x86-64-v3 features this build was compiled with (empty for a baseline build and on
/// other architectures).
pub fn compiled_features() -> Vec<&'static str> {
    let mut compiled = Vec::new();
    macro_rules! compiled {
        ($($feature:tt),*) => {
            $(if cfg!(target_feature = $feature) {
                compiled.push($feature);
            })*
        };
    }
    compiled!("avx", "avx2", "fma", "bmi1", "bmi2", "lzcnt", "movbe");
    compiled
}

/// The compiled features this processor lacks.
pub fn missing_features() -> Vec<&'static str> {
    #[cfg(target_arch = "x86_64")]
    {
        let mut missing = Vec::new();
        macro_rules! missing {
            ($($feature:tt),*) => {
                $(if cfg!(target_feature = $feature) && !std::arch::is_x86_feature_detected!($feature) {
                    missing.push($feature);
                })*
            };
        }
        missing!("avx", "avx2", "fma", "bmi1", "bmi2", "lzcnt", "movbe");
        missing
    }
    #[cfg(not(target_arch = "x86_64"))]
    Vec::new()
}
