//! Reads typed values from the fuzzer's bytes (zeros once they run out).

pub struct Input<'a>(pub &'a [u8]);

impl<'a> Input<'a> {
    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }

    /// A float: mostly `typical`, or a special value, or any 8 bytes as an f64.
    pub fn f64_near(&mut self, typical: f64) -> f64 {
        match self.u8() % 16 {
            0..=7 => typical,
            8 => f64::NAN,
            9 => f64::INFINITY,
            10 => f64::NEG_INFINITY,
            11 => 0.0,
            12 => -typical,
            13 => typical * f64::from(self.u8()) / 16.0,
            _ => {
                let mut b = [0u8; 8];
                b.iter_mut().for_each(|x| *x = self.u8());
                f64::from_le_bytes(b)
            }
        }
    }

    pub fn rest(&self) -> &'a [u8] {
        self.0
    }
}
