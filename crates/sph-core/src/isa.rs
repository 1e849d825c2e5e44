//! The instruction set of the pair loops, chosen when they first run.
//!
//! A plain `cargo build --release` targets the baseline of the architecture (SSE2 on x86-64),
//! which every CPU of it runs. The pair loops, where a step spends most of its time (the
//! sweeps of the pair pass with their neighbour scan and kernel factors, and the formula of
//! every pair term and field term), are compiled once more
//! for each instruction set of one list (`multiversioned!` in this module) by the
//! [`multiversion`] crate, which runs the widest the CPU has (AVX-512, AVX2 with FMA, NEON on
//! ARM) and the baseline build on any other. No `RUSTFLAGS` are needed.
//!
//! The results do not depend on the instruction set: no formula asks for a fused multiply-add
//! (`mul_add`) and the compiler neither contracts nor reorders floating-point operations, so
//! every version computes the same operations in the same order (frames are byte-identical
//! with and without `-C target-cpu=native`).

/// Compiles the function it wraps once per instruction set of the pair loops and runs the
/// widest the CPU has (see [`isa`](crate::isa)). Every function of the pair loops uses this
/// list, so that [`instruction_set`] names the version they run.
macro_rules! multiversioned {
    ($item:item) => {
        #[multiversion::multiversion(targets(
            "x86_64+avx512f+avx512bw+avx512cd+avx512dq+avx512vl+avx2+fma",
            "x86_64+avx2+fma",
            "aarch64+neon"
        ))]
        $item
    };
}

pub(crate) use multiversioned;

multiversioned! {
    /// The instruction set the pair loops run with on this CPU: `avx512`, `avx2+fma`, `neon`, or
    /// the baseline of the build (`sse2` on x86-64, `portable` elsewhere).
    pub fn instruction_set() -> &'static str {
        multiversion::target::match_target! {
            "x86_64+avx512f+avx512bw+avx512cd+avx512dq+avx512vl+avx2+fma" => "avx512",
            "x86_64+avx2+fma" => "avx2+fma",
            "aarch64+neon" => "neon",
            "x86_64" => "sse2",
            _ => "portable",
        }
    }
}

#[cfg(test)]
mod tests {
    /// The name agrees with what the CPU reports.
    #[test]
    fn the_instruction_set_is_the_widest_the_cpu_has() {
        let isa = super::instruction_set();
        #[cfg(target_arch = "x86_64")]
        {
            let avx2 = is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma");
            assert_eq!(isa == "sse2", !avx2 && isa != "avx512", "{isa}");
            if avx2 && !is_x86_feature_detected!("avx512f") {
                assert_eq!(isa, "avx2+fma");
            }
        }
        assert!(["avx512", "avx2+fma", "neon", "sse2", "portable"].contains(&isa));
    }
}
