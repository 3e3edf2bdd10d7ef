//! The instruction-set check at start-up. This repository builds for the CPU it is built on
//! (`target-cpu=native`, `.cargo/config.toml`); a binary carried to a CPU without one of
//! those extensions should say so in one line, not die of an illegal instruction mid-run.

/// The first extension this build was compiled to use that the running CPU lacks.
#[cfg(target_arch = "x86_64")]
pub fn missing_feature() -> Option<&'static str> {
    macro_rules! check {
        ($($f:tt),* $(,)?) => {
            $(if cfg!(target_feature = $f) && !std::arch::is_x86_feature_detected!($f) {
                return Some($f);
            })*
        };
    }
    check!(
        "sse3",
        "ssse3",
        "sse4.1",
        "sse4.2",
        "sse4a",
        "popcnt",
        "avx",
        "avx2",
        "fma",
        "f16c",
        "bmi1",
        "bmi2",
        "lzcnt",
        "movbe",
        "adx",
        "aes",
        "pclmulqdq",
        "sha",
        "rdrand",
        "rdseed",
        "vaes",
        "vpclmulqdq",
        "gfni",
        "avx512f",
        "avx512cd",
        "avx512bw",
        "avx512dq",
        "avx512vl",
        "avx512ifma",
        "avx512vbmi",
        "avx512vbmi2",
        "avx512vnni",
        "avx512bitalg",
        "avx512vpopcntdq",
        "avx512bf16",
        "avx512fp16",
    );
    None
}

/// No extension checks off x86-64.
#[cfg(not(target_arch = "x86_64"))]
pub fn missing_feature() -> Option<&'static str> {
    None
}
