//! Borrowed camera frames: the zero-copy input of every vision function, and what a
//! [`Camera`](crate::hardware::Camera) hands out. Its own module, so `hardware` and `vision` both
//! depend on it and not on each other.

use image::RgbImage;

/// Why a borrowed buffer is not a valid RGB8 frame.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FrameError {
    /// The row stride is shorter than one row of pixels (`3 · width` bytes).
    #[error("row stride {stride} B is shorter than a row of {width} RGB8 pixels ({} B)", 3 * (*width as u64))]
    StrideTooShort {
        /// Row stride in bytes.
        stride: usize,
        /// Frame width in pixels.
        width: u32,
    },
    /// The buffer holds fewer bytes than `stride · (height − 1) + 3 · width`.
    #[error("buffer of {len} B is too short for a {width}x{height} frame with stride {stride} B (needs {needed} B)")]
    BufferTooShort {
        /// Buffer length in bytes.
        len: usize,
        /// Bytes the frame needs.
        needed: usize,
        /// Frame width in pixels.
        width: u32,
        /// Frame height in pixels.
        height: u32,
        /// Row stride in bytes.
        stride: usize,
    },
    /// `stride · height` does not fit in `usize`.
    #[error("a {width}x{height} frame with stride {stride} B overflows the address space")]
    TooLarge {
        /// Frame width in pixels.
        width: u32,
        /// Frame height in pixels.
        height: u32,
        /// Row stride in bytes.
        stride: usize,
    },
}

/// A borrowed, interleaved RGB8 frame: `height` rows of `width` pixels, row `y` starting at
/// byte `y · stride` of `data`. Pixel coordinates: x = column, y = row, pixel centres at integers.
///
/// Build one over a camera's own buffer with [`RgbView::new`] (no copy), or from an
/// [`image::RgbImage`] with `RgbView::from(&image)`. A 0×0 frame is valid (it has no pool).
#[derive(Debug, Clone, Copy)]
pub struct RgbView<'a> {
    width: u32,
    height: u32,
    stride: usize,
    data: &'a [u8],
}

impl<'a> RgbView<'a> {
    /// Wraps a camera buffer: `stride` is the distance in bytes between row starts
    /// (at least `3 · width`; padding bytes after each row are ignored).
    ///
    /// # Errors
    /// [`FrameError`] when the stride or the buffer is too short for the stated size.
    pub fn new(width: u32, height: u32, stride: usize, data: &'a [u8]) -> Result<Self, FrameError> {
        let row_bytes = 3 * width as usize;
        if stride < row_bytes {
            return Err(FrameError::StrideTooShort { stride, width });
        }
        let needed = match height {
            0 => 0,
            h => stride
                .checked_mul(h as usize - 1)
                .and_then(|b| b.checked_add(row_bytes))
                .ok_or(FrameError::TooLarge {
                    width,
                    height,
                    stride,
                })?,
        };
        if data.len() < needed {
            return Err(FrameError::BufferTooShort {
                len: data.len(),
                needed,
                width,
                height,
                stride,
            });
        }
        Ok(Self {
            width,
            height,
            stride,
            data,
        })
    }

    /// Frame width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Frame height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// `(width, height)` in pixels.
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Whether the pixel at (`x`, `y`) has its blue byte above `cutoff`; `false` outside the
    /// frame (the zero padding that border following assumes).
    #[inline]
    pub(crate) fn blue_at(&self, x: i64, y: i64, cutoff: u8) -> bool {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return false;
        }
        blue_above(self.row(y as u32), x as usize, cutoff)
    }

    /// The `3 · width` bytes of row `y` (R, G, B interleaved); empty past the last row.
    pub fn row(&self, y: u32) -> &'a [u8] {
        if y >= self.height {
            return &[];
        }
        let start = y as usize * self.stride;
        self.data
            .get(start..start + 3 * self.width as usize)
            .unwrap_or(&[])
    }
}

/// Whether pixel `x` of a row (as from [`RgbView::row`]) has its blue byte above `cutoff`;
/// `false` past the row's end.
#[inline(always)]
pub(crate) fn blue_above(row: &[u8], x: usize, cutoff: u8) -> bool {
    row.get(3 * x + 2).is_some_and(|&b| b > cutoff)
}

impl<'a> From<&'a RgbImage> for RgbView<'a> {
    fn from(image: &'a RgbImage) -> Self {
        let (width, height) = image.dimensions();
        Self {
            width,
            height,
            stride: 3 * width as usize,
            data: image.as_raw(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strided_view_reads_rows_and_skips_padding() -> Result<(), FrameError> {
        // 2x2 frame, 8-byte stride (2 bytes of padding per row), last row unpadded.
        let data = [1, 2, 3, 4, 5, 6, 99, 99, 7, 8, 9, 10, 11, 12];
        let view = RgbView::new(2, 2, 8, &data)?;
        assert_eq!(view.row(0), &[1, 2, 3, 4, 5, 6]);
        assert_eq!(view.row(1), &[7, 8, 9, 10, 11, 12]);
        assert!(view.row(2).is_empty());
        Ok(())
    }

    #[test]
    fn rejects_short_stride_and_buffer() {
        assert!(matches!(
            RgbView::new(4, 1, 11, &[0; 12]),
            Err(FrameError::StrideTooShort { .. })
        ));
        assert!(matches!(
            RgbView::new(2, 2, 6, &[0; 11]),
            Err(FrameError::BufferTooShort { needed: 12, .. })
        ));
        assert!(matches!(
            RgbView::new(1, u32::MAX, usize::MAX / 2, &[0; 3]),
            Err(FrameError::TooLarge { .. })
        ));
    }

    #[test]
    fn empty_frames_are_valid() {
        assert!(RgbView::new(0, 0, 0, &[]).is_ok());
        assert!(RgbView::new(0, 5, 0, &[]).is_ok());
        assert!(RgbView::new(5, 0, 15, &[]).is_ok());
    }

    #[test]
    fn view_of_an_image_matches_its_pixels() {
        let image = RgbImage::from_fn(3, 2, |x, y| image::Rgb([x as u8, y as u8, 7]));
        let view = RgbView::from(&image);
        assert_eq!(view.dimensions(), (3, 2));
        assert_eq!(view.row(1), &[0, 1, 7, 1, 1, 7, 2, 1, 7]);
    }
}
