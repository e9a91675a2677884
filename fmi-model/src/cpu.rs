//! A model's hot loop compiled twice, portable and for AVX, and chosen by the CPU it runs on.
//!
//! Both builds run the same operations in the same order (no fused multiply-add, which would
//! round differently), so they give the same results bit for bit; the AVX build uses
//! three-operand instructions, where SSE2 needs a register copy before about every other
//! arithmetic operation.

/// The CPU features a model may use, asked once when an instance is made: the first question
/// runs cpuid several times, a trap to the hypervisor each in a virtual machine, which would
/// otherwise fall on the first step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Cpu {
    avx: bool,
}

impl Cpu {
    /// The features of the CPU this runs on.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        return Cpu {
            avx: std::arch::is_x86_feature_detected!("avx"),
        };
        #[cfg(not(target_arch = "x86_64"))]
        Cpu::portable()
    }

    /// No optional feature: the portable build everywhere.
    pub const fn portable() -> Self {
        Cpu { avx: false }
    }

    /// Whether the CPU has AVX (false off x86-64, and for [`Cpu::portable`]).
    #[inline(always)]
    pub fn has_avx(self) -> bool {
        self.avx
    }
}

/// Inside an `impl` block: a method `$name` that runs `$body` (an `#[inline(always)]` method
/// of the same arguments) compiled for AVX where the [`Cpu`] it is given has AVX, else its
/// portable build; the two builds are the methods `$portable` and `$avx` (the latter an
/// `unsafe fn` for x86-64 only, which tests may call directly where the CPU has AVX), all
/// three with the visibility given.
///
/// ```ignore
/// fmi_model::avx_multiversion! {
///     fn advance_on(&mut self, cpu, h: f64) -> Result<(), StepError>
///         = advance_inline, portable advance_portable, avx advance_avx;
/// }
/// ```
#[macro_export]
macro_rules! avx_multiversion {
    (
        $(#[$attr:meta])*
        $vis:vis fn $name:ident(&mut self, $cpu:ident $(, $arg:ident: $ty:ty)* $(,)?) -> $ret:ty
            = $body:ident, portable $portable:ident, avx $avx:ident;
    ) => {
        $(#[$attr])*
        #[inline]
        $vis fn $name(&mut self, $cpu: $crate::cpu::Cpu $(, $arg: $ty)*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            if $cpu.has_avx() {
                // SAFETY: Cpu::has_avx is true only where Cpu::detect found AVX on this CPU.
                return unsafe { self.$avx($($arg),*) };
            }
            #[cfg(not(target_arch = "x86_64"))]
            let _ = $cpu;
            self.$portable($($arg),*)
        }

        #[doc = concat!("[`Self::", stringify!($body), "`] in a function of its own, so that \
            the AVX path does not pay its prologue.")]
        #[inline(never)]
        $vis fn $portable(&mut self $(, $arg: $ty)*) -> $ret {
            self.$body($($arg),*)
        }

        #[doc = concat!("[`Self::", stringify!($body), "`] compiled for AVX, with the same \
            results bit for bit (see `fmi_model::cpu`).")]
        ///
        /// # Safety
        /// The CPU must have AVX.
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx")]
        $vis unsafe fn $avx(&mut self $(, $arg: $ty)*) -> $ret {
            self.$body($($arg),*)
        }
    };
}
