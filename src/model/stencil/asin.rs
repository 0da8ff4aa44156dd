//! The `asin` of the pose stencil: fdlibm's rational approximation for
//! arguments up to 0.5 (`asin(x) = x + x * x^2 * P(x^2) / Q(x^2)`), one
//! value or several lanes side by side, and its error bound against libm.
//!
//! ```
//! use slipnav::model::stencil::{ASIN_ERR, asin_small};
//!
//! for x in [-0.5, -0.1, 0.0, 0.25, 0.5] {
//!     assert!((asin_small(x) - f64::asin(x)).abs() <= ASIN_ERR);
//! }
//! ```

/// Bound on `|asin_small(x) - asin(x)|` for `|x| <= 0.5`, radians: the
/// approximation is within 2 ulp of the true value and libm within 1, so
/// 4 ulp of 0.53 (`4.4e-16`); the test sweeps it.
pub const ASIN_ERR: f64 = 1e-15;

/// fdlibm's `asin` for `|x| <= 0.5`: `x + x * x^2 * P(x^2) / Q(x^2)`.
#[inline]
#[expect(
    clippy::excessive_precision,
    reason = "fdlibm's coefficients, kept digit for digit so they can be checked against the source"
)]
pub fn asin_small(x: f64) -> f64 {
    const PS0: f64 = 1.666_666_666_666_666_57e-01;
    const PS1: f64 = -3.255_658_186_224_009_15e-01;
    const PS2: f64 = 2.012_125_321_348_629_26e-01;
    const PS3: f64 = -4.005_553_450_067_941_14e-02;
    const PS4: f64 = 7.915_349_942_898_145_32e-04;
    const PS5: f64 = 3.479_331_075_960_211_68e-05;
    const QS1: f64 = -2.403_394_911_734_414_22;
    const QS2: f64 = 2.020_945_760_233_505_69;
    const QS3: f64 = -6.882_839_716_054_532_93e-01;
    const QS4: f64 = 7.703_815_055_590_193_53e-02;
    let t = x * x;
    let p = t * (PS0 + t * (PS1 + t * (PS2 + t * (PS3 + t * (PS4 + t * PS5)))));
    let q = 1.0 + t * (QS1 + t * (QS2 + t * (QS3 + t * QS4)));
    x + x * (p / q)
}

/// [`asin_small`] of each lane, the same arithmetic.
#[inline]
pub(super) fn asin_lanes<const N: usize>(x: [f64; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for l in 0..N {
        out[l] = asin_small(x[l]);
    }
    out
}
