//! The overflow policy of every `Scalar` operation, tested at its boundaries.

use ndo_smc::Scalar;

#[test]
fn f32_sanitize_maps_nan_to_zero_and_clamps_to_the_signal_range() {
    assert_eq!(f32::NAN.sanitize(), 0.0);
    assert_eq!(f32::INFINITY.sanitize(), 1.0e6);
    assert_eq!(f32::NEG_INFINITY.sanitize(), -1.0e6);
    assert_eq!(2.0e6f32.sanitize(), 1.0e6);
    assert_eq!(999_999.0f32.sanitize(), 999_999.0);
    assert_eq!((-3.5f32).sanitize(), -3.5);
}

#[test]
fn sign_and_clamp() {
    assert_eq!(Scalar::sign(-0.0f32), 0.0);
    assert_eq!(Scalar::sign(1e-30f32), 1.0);
    assert_eq!(Scalar::sign(-7.0f32), -1.0);
    assert_eq!(5.0f32.clamp_to(-1.0, 2.0), 2.0);
    assert_eq!((-5.0f32).clamp_to(-1.0, 2.0), -1.0);
    assert_eq!(0.5f32.clamp_to(-1.0, 2.0), 0.5);
}

#[cfg(feature = "fixed-point")]
mod fixed {
    use ndo_smc::{I16F16, Scalar};

    const LSB: I16F16 = I16F16::from_bits(1);

    fn q(x: f64) -> I16F16 {
        I16F16::from_f64(x)
    }

    #[test]
    fn add_sub_saturate_at_the_range_ends() {
        assert_eq!(I16F16::MAX.add(LSB), I16F16::MAX);
        assert_eq!(I16F16::MAX.add(I16F16::MAX), I16F16::MAX);
        assert_eq!(I16F16::MIN.sub(LSB), I16F16::MIN);
        assert_eq!(I16F16::MIN.add(I16F16::MIN), I16F16::MIN);
        // One LSB inside the range is still exact.
        assert_eq!(I16F16::MAX.sub(LSB).add(LSB), I16F16::MAX);
        assert_eq!(q(32767.0).add(q(0.5)).to_f64(), 32767.5);
    }

    #[test]
    fn mul_saturates_and_rounds_toward_minus_infinity() {
        assert_eq!(I16F16::MAX.mul(q(2.0)), I16F16::MAX);
        assert_eq!(I16F16::MIN.mul(q(2.0)), I16F16::MIN);
        assert_eq!(I16F16::MIN.mul(q(-1.0)), I16F16::MAX);
        assert_eq!(q(200.0).mul(q(200.0)), I16F16::MAX); // 40000 > 32768
        assert_eq!(q(181.0).mul(q(181.0)).to_f64(), 32761.0); // just inside
        // 1 LSB · 0.5 = 0.5 LSB → floor 0; −1 LSB · 0.5 = −0.5 LSB → floor −1 LSB.
        assert_eq!(LSB.mul(q(0.5)), I16F16::ZERO);
        assert_eq!(LSB.neg().mul(q(0.5)), LSB.neg());
        // 3 LSB · 0.5 = 1.5 LSB → 1 LSB.
        assert_eq!(I16F16::from_bits(3).mul(q(0.5)), LSB);
    }

    #[test]
    fn neg_saturates_at_min() {
        assert_eq!(I16F16::MIN.neg(), I16F16::MAX);
        assert_eq!(I16F16::MAX.neg().to_bits(), I16F16::MIN.to_bits() + 1);
        assert_eq!(I16F16::MIN.sign(), q(-1.0));
    }

    #[test]
    fn quantisation_rounds_to_nearest_saturates_and_maps_nan_to_min() {
        assert_eq!(I16F16::from_f32(40000.0), I16F16::MAX);
        assert_eq!(I16F16::from_f32(-40000.0), I16F16::MIN);
        assert_eq!(I16F16::from_f32(f32::INFINITY), I16F16::MAX);
        assert_eq!(I16F16::from_f32(f32::NEG_INFINITY), I16F16::MIN);
        // NaN must not pass a range check as a plausible 0: it becomes MIN.
        assert_eq!(I16F16::from_f32(f32::NAN), I16F16::MIN);
        assert_eq!(I16F16::from_f64(f64::NAN), I16F16::MIN);
        assert_eq!(I16F16::from_f32(-f32::NAN), I16F16::MIN);
        assert_eq!(I16F16::from_f32(-32768.0), I16F16::MIN);
        let lsb = 1.0 / 65536.0;
        assert_eq!(I16F16::from_f64(0.4 * lsb), I16F16::ZERO);
        assert_eq!(I16F16::from_f64(0.6 * lsb), LSB);
        assert_eq!(I16F16::from_f64(1.5 * lsb).to_bits(), 2); // tie → even
        assert_eq!(I16F16::from_f64(2.5 * lsb).to_bits(), 2); // tie → even
        // 0.1 = 6553.6 LSB → 6554 LSB.
        assert_eq!(I16F16::from_f32(0.1).to_bits(), 6554);
    }

    #[test]
    fn to_float_is_exact_in_f64_and_rounds_in_f32() {
        assert_eq!(I16F16::MAX.to_f64(), 32768.0 - 1.0 / 65536.0);
        // 32 significant bits do not fit f32's 24: the largest value rounds up to 2^15.
        assert_eq!(I16F16::MAX.to_f32(), 32768.0);
        assert_eq!(I16F16::MIN.to_f32(), -32768.0);
        assert_eq!(LSB.to_f32(), 1.0 / 65536.0);
    }

    #[test]
    fn sanitize_is_the_identity() {
        for x in [I16F16::MIN, I16F16::MAX, LSB, I16F16::ZERO] {
            assert_eq!(x.sanitize(), x);
        }
    }
}
