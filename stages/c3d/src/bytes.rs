//! Bounds-checked reading of the three C3D processor formats.
//!
//! * Intel: little-endian integers, IEEE-754 floats.
//! * DEC (VAX): little-endian integers; floats in VAX F_floating — the two
//!   16-bit halves stored high half first, exponent bias 128 with the hidden
//!   bit at 0.5, so the value is the word-swapped IEEE reading divided by 4
//!   (computed here from sign, exponent and fraction so the VAX values that
//!   IEEE would read as infinities stay finite).
//! * SGI/MIPS: big-endian integers, IEEE-754 floats.

use crate::C3dError;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    /// From the fourth byte of the parameter section (83 + n).
    pub fn from_code(code: u8) -> Option<Processor> {
        match code {
            84 => Some(Processor::Intel),
            85 => Some(Processor::Dec),
            86 => Some(Processor::Mips),
            _ => None,
        }
    }

    pub fn code(self) -> u8 {
        match self {
            Processor::Intel => 84,
            Processor::Dec => 85,
            Processor::Mips => 86,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Processor::Intel => "Intel",
            Processor::Dec => "DEC",
            Processor::Mips => "SGI/MIPS",
        }
    }

    pub fn i16(self, b: [u8; 2]) -> i16 {
        match self {
            Processor::Mips => i16::from_be_bytes(b),
            _ => i16::from_le_bytes(b),
        }
    }

    pub fn u16(self, b: [u8; 2]) -> u16 {
        self.i16(b) as u16
    }

    pub fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            Processor::Dec => dec_f32(b),
        }
    }
}

/// VAX F_floating to IEEE single.
pub fn dec_f32(b: [u8; 4]) -> f32 {
    let bits = u32::from_le_bytes([b[2], b[3], b[0], b[1]]);
    let exponent = ((bits >> 23) & 0xff) as i32;
    if exponent == 0 {
        // Zero (sign 0) or a VAX reserved operand (sign 1): read both as 0.
        return 0.0;
    }
    let sign = if bits >> 31 == 1 { -1.0 } else { 1.0 };
    let mantissa = 1.0 + (bits & 0x7f_ffff) as f64 / (1u32 << 23) as f64;
    (sign * mantissa * 2f64.powi(exponent - 129)) as f32
}

/// IEEE single to VAX F_floating (for the writer's tests and DEC output).
pub fn f32_to_dec(v: f32) -> [u8; 4] {
    if v == 0.0 || !v.is_finite() {
        return [0; 4];
    }
    let (m, e) = frexp(v.abs() as f64); // v = m·2^e, m in [0.5, 1)
    let exponent = e + 128;
    if !(1..=255).contains(&exponent) {
        return [0; 4];
    }
    let fraction = ((m * 2.0 - 1.0) * (1u32 << 23) as f64).round() as u32 & 0x7f_ffff;
    let bits = ((v.is_sign_negative() as u32) << 31) | ((exponent as u32) << 23) | fraction;
    let le = bits.to_le_bytes();
    [le[2], le[3], le[0], le[1]]
}

fn frexp(x: f64) -> (f64, i32) {
    let mut e = x.log2().floor() as i32 + 1;
    let mut m = x / 2f64.powi(e);
    while m >= 1.0 {
        m /= 2.0;
        e += 1;
    }
    while m < 0.5 {
        m *= 2.0;
        e -= 1;
    }
    (m, e)
}

/// A byte slice with checked, processor-aware reads that name the field.
#[derive(Clone, Copy)]
pub struct Bytes<'a> {
    pub data: &'a [u8],
    pub processor: Processor,
}

impl<'a> Bytes<'a> {
    pub fn slice(&self, offset: usize, len: usize, field: &str) -> Result<&'a [u8], C3dError> {
        offset
            .checked_add(len)
            .filter(|&end| end <= self.data.len())
            .map(|end| &self.data[offset..end])
            .ok_or_else(|| C3dError::Truncated { field: field.to_string(), offset, needed: len, len: self.data.len() })
    }

    pub fn u8(&self, offset: usize, field: &str) -> Result<u8, C3dError> {
        Ok(self.slice(offset, 1, field)?[0])
    }

    pub fn i8(&self, offset: usize, field: &str) -> Result<i8, C3dError> {
        Ok(self.u8(offset, field)? as i8)
    }

    pub fn i16(&self, offset: usize, field: &str) -> Result<i16, C3dError> {
        let s = self.slice(offset, 2, field)?;
        Ok(self.processor.i16([s[0], s[1]]))
    }

    pub fn u16(&self, offset: usize, field: &str) -> Result<u16, C3dError> {
        Ok(self.i16(offset, field)? as u16)
    }

    pub fn f32(&self, offset: usize, field: &str) -> Result<f32, C3dError> {
        let s = self.slice(offset, 4, field)?;
        Ok(self.processor.f32([s[0], s[1], s[2], s[3]]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dec_floats_round_trip_and_known_values() {
        // 1.0 in VAX F: exponent 129, fraction 0 → bits 0x40800000, words swapped.
        assert_eq!(dec_f32([0x80, 0x40, 0x00, 0x00]), 1.0);
        assert_eq!(dec_f32([0x80, 0xC0, 0x00, 0x00]), -1.0);
        assert_eq!(dec_f32([0, 0, 0, 0]), 0.0);
        for v in [1.0f32, -2.5, 0.1, 1234.5678, 3.0e-30, -7.0e30, 100.0] {
            assert_eq!(dec_f32(f32_to_dec(v)), v, "{v}");
        }
    }

    #[test]
    fn mips_is_big_endian() {
        assert_eq!(Processor::Mips.i16([0x01, 0x02]), 0x0102);
        assert_eq!(Processor::Intel.i16([0x01, 0x02]), 0x0201);
        assert_eq!(Processor::Mips.f32(1.5f32.to_be_bytes()), 1.5);
    }
}
