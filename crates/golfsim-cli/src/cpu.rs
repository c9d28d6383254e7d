//! The check that this CPU runs the instructions the binary was built for.
//!
//! `.cargo/config.toml` builds for x86-64-v3. Started on an older CPU, such a binary would
//! die at its first AVX2 instruction with "illegal instruction"; [`check`] reads the CPU's
//! feature flags first and says what is missing and how to rebuild. The decoding exists only
//! in such builds (and the tests): a portable or non-x86 build has nothing to check.

/// The x86-64-v3 features above the baseline (x86-64-v2's and v3's), as `(name, CPUID
/// register, bit)`.
#[cfg(any(test, all(target_arch = "x86_64", target_feature = "avx2")))]
const V3_FEATURES: [(&str, Register, u32); 16] = [
    ("sse3", Register::Leaf1Ecx, 0),
    ("ssse3", Register::Leaf1Ecx, 9),
    ("fma", Register::Leaf1Ecx, 12),
    ("cx16", Register::Leaf1Ecx, 13),
    ("sse4.1", Register::Leaf1Ecx, 19),
    ("sse4.2", Register::Leaf1Ecx, 20),
    ("movbe", Register::Leaf1Ecx, 22),
    ("popcnt", Register::Leaf1Ecx, 23),
    ("osxsave", Register::Leaf1Ecx, 27),
    ("avx", Register::Leaf1Ecx, 28),
    ("f16c", Register::Leaf1Ecx, 29),
    ("bmi1", Register::Leaf7Ebx, 3),
    ("avx2", Register::Leaf7Ebx, 5),
    ("bmi2", Register::Leaf7Ebx, 8),
    // `lahf` in 64-bit mode and `lzcnt` (AMD's ABM bit).
    ("lahf", Register::ExtEcx, 0),
    ("lzcnt", Register::ExtEcx, 5),
];

/// A CPUID output register: leaf 1's ECX, leaf 7 (sub-leaf 0)'s EBX, leaf 0x8000_0001's ECX.
#[cfg(any(test, all(target_arch = "x86_64", target_feature = "avx2")))]
#[derive(Clone, Copy)]
enum Register {
    Leaf1Ecx,
    Leaf7Ebx,
    ExtEcx,
}

/// The names of the x86-64-v3 features whose bits are clear in the three CPUID registers.
#[cfg(any(test, all(target_arch = "x86_64", target_feature = "avx2")))]
pub fn missing_features(leaf1_ecx: u32, leaf7_ebx: u32, ext_ecx: u32) -> Vec<&'static str> {
    V3_FEATURES
        .iter()
        .filter(|(_, register, bit)| {
            let value = match register {
                Register::Leaf1Ecx => leaf1_ecx,
                Register::Leaf7Ebx => leaf7_ebx,
                Register::ExtEcx => ext_ecx,
            };
            value >> bit & 1 == 0
        })
        .map(|(name, _, _)| *name)
        .collect()
}

/// Ok if this CPU has every x86-64-v3 feature (or the binary was built without them); else
/// the message to print.
pub fn check() -> Result<(), String> {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    {
        // `cpuid` only reads the CPU's identification. The intrinsic is a safe function in
        // the current toolchain (1.95) and was an unsafe one in older releases, which the
        // workspace's rust-version may still meet; hence the block and its allow.
        #[allow(unused_unsafe)]
        let read =
            |leaf: u32, sub_leaf: u32| unsafe { std::arch::x86_64::__cpuid_count(leaf, sub_leaf) };
        let leaf7_ebx = if read(0, 0).eax >= 7 {
            read(7, 0).ebx
        } else {
            0
        };
        let ext_ecx = if read(0x8000_0000, 0).eax >= 0x8000_0001 {
            read(0x8000_0001, 0).ecx
        } else {
            0
        };
        let missing = missing_features(read(1, 0).ecx, leaf7_ebx, ext_ecx);
        if !missing.is_empty() {
            return Err(format!(
                "this golfsim was built for x86-64-v3 CPUs (.cargo/config.toml), and this CPU \
                 lacks {}; rebuild the portable baseline with \
                 RUSTFLAGS=\"-C target-cpu=x86-64\" cargo build --release (README, \"Building for your CPU\")",
                missing.join(", ")
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cpu_without_any_feature_misses_all_sixteen_and_one_with_all_misses_none() {
        assert_eq!(missing_features(0, 0, 0).len(), 16);
        assert!(missing_features(u32::MAX, u32::MAX, u32::MAX).is_empty());
    }

    #[test]
    fn an_avx_cpu_of_2011_lacks_exactly_fma_movbe_f16c_bmi_avx2_and_lzcnt() {
        // The feature set of Intel's Sandy Bridge generation: leaf 1 ECX with every bit set
        // but FMA (12), MOVBE (22) and F16C (29), nothing in leaf 7, only LAHF in 0x8000_0001.
        let leaf1_ecx = !((1 << 12) | (1 << 22) | (1 << 29));
        assert_eq!(
            missing_features(leaf1_ecx, 0, 0x1),
            ["fma", "movbe", "f16c", "bmi1", "avx2", "bmi2", "lzcnt"]
        );
    }

    #[test]
    fn this_machine_passes_the_check_it_runs_on() {
        // The tests run on the machine they were built on: built for v3, it has v3.
        assert_eq!(check(), Ok(()));
    }
}
