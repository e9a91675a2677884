//! Numbers as the results write them: the shortest text that reads back as the same f64, in
//! the layout of Rust's `{:?}` (the references' format). Written with zmij (Schubfach) because
//! formatting was half of the instructions of a run recorded at every step; zmij lays out
//! 1e-5 <= |x| < 1e-4 in fixed notation and writes "e+" where `{:?}` writes an exponent and
//! "e", so those are laid out again here. The one difference left: where two shortest texts
//! are equally near the number (an f64 of 17 significant digits and a 5 after them exactly,
//! only where its binary fraction is short, e.g. 917768459184188.25), zmij writes the even
//! last digit and `{:?}` the larger; none of the shipped scenarios has such a number.
use std::io::{self, Write};

/// A reusable formatting buffer.
#[derive(Default)]
pub struct Numbers {
    buffer: zmij::Buffer,
}

impl Numbers {
    /// Writes `x` as `{:?}` does.
    #[inline]
    pub fn write(&mut self, w: &mut impl Write, x: f64) -> io::Result<()> {
        if !x.is_finite() {
            return w.write_all(if x.is_nan() {
                b"NaN"
            } else if x > 0.0 {
                b"inf"
            } else {
                b"-inf"
            });
        }
        let s = self.buffer.format_finite(x).as_bytes();
        let (sign, body) = match s.split_first() {
            Some((b'-', body)) => (&b"-"[..], body),
            _ => (&b""[..], s),
        };
        if let Some(digits) = body.strip_prefix(b"0.0000") {
            // 1e-5 <= |x| < 1e-4: "0.0000d[ddd]" is "d[.ddd]e-5".
            if digits.first().is_some_and(|d| *d != b'0') {
                w.write_all(sign)?;
                w.write_all(&digits[..1])?;
                if digits.len() > 1 {
                    w.write_all(b".")?;
                    w.write_all(&digits[1..])?;
                }
                return w.write_all(b"e-5");
            }
        }
        match s.iter().position(|c| *c == b'+') {
            // "de+N": "deN".
            Some(plus) => {
                w.write_all(&s[..plus])?;
                w.write_all(&s[plus + 1..])
            }
            None => w.write_all(s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(x: f64) -> String {
        let mut out = Vec::new();
        Numbers::default().write(&mut out, x).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn numbers_are_written_as_rusts_debug_format_writes_them() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-5,
            -1e-5,
            1.5e-5,
            9.999999999999999e-5,
            1e-4,
            0.00012,
            1e-6,
            1e-300,
            5e-324,
            1e15,
            1e16,
            1.5e16,
            123456789.125,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.17453292519943295,
        ];
        for x in special {
            assert_eq!(text(x), format!("{x:?}"), "{x:e}");
        }
        // 10^6 values from 1e-300 to 1e10, both signs, from a fixed sequence: any difference
        // from {:?} is a failure.
        let mut z = 0x9E37_79B9_7F4A_7C15u64;
        let mut differ = Vec::new();
        for _ in 0..1_000_000 {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut r = z;
            r = (r ^ (r >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            r = (r ^ (r >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            r ^= r >> 31;
            let exponent = (r >> 53) as f64 / 2048.0 * 310.0 - 300.0;
            let mantissa = (r & ((1 << 52) - 1)) as f64 / (1u64 << 52) as f64;
            let x =
                (1.0 + mantissa) * 10f64.powf(exponent) * if r & 1 << 52 != 0 { -1.0 } else { 1.0 };
            if text(x) != format!("{x:?}") {
                differ.push(x);
            }
        }
        assert!(
            differ.is_empty(),
            "{} differ, e.g. {:?}",
            differ.len(),
            &differ[..differ.len().min(5)]
        );
    }

    #[test]
    #[allow(clippy::excessive_precision)] // the literals are the numbers' exact values
    fn where_two_shortest_texts_are_equally_near_the_even_one_is_written() {
        // 917768459184188.25 lies halfway between the 17-digit texts ...188.2 and ...188.3:
        // `{:?}` writes the larger, zmij the even one. Both read back as the number.
        for (x, debug, ours) in [
            (917768459184188.25, "917768459184188.3", "917768459184188.2"),
            (
                -8889396156541.0625,
                "-8889396156541.063",
                "-8889396156541.062",
            ),
        ] {
            assert_eq!(format!("{x:?}"), debug);
            assert_eq!(text(x), ours);
            assert_eq!(ours.parse::<f64>().unwrap(), x);
        }
    }
}
