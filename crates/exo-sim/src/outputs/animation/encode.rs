//! The GIF encoding of the animation's frames: one global palette (the frames' colours, every
//! pixel mapped to its nearest entry through a 15-bit table), and after the first frame only
//! the rectangle that changed, its unchanged pixels transparent, so a still chair or ground
//! costs nothing and the file stays small. Frames are drawn, mapped and LZW-compressed
//! (the gif crate's encoder, weezl) in parallel (rayon), [`CHUNK`] at a time, and written in
//! order.

use std::io::Write;

use gif::{DisposalMethod, Encoder, Frame, Repeat};
use rayon::prelude::*;

use crate::outputs::WriteError;

/// Frames in memory at once (their palette indices, one byte a pixel).
pub const CHUNK: usize = 32;

/// A palette and its nearest-colour table.
pub struct Palette {
    /// The colours, then the transparent entry.
    table: Vec<u8>,
    /// The nearest colour of each 5-bit-a-channel colour.
    nearest: Vec<u8>,
    /// The palette index of the transparent pixels (one past the colours).
    transparent: u8,
}

impl Palette {
    /// The palette of `colours` (at most 255).
    pub fn new(colours: &[(u8, u8, u8)]) -> Palette {
        let colours = &colours[..colours.len().min(255)];
        let mut table: Vec<u8> = colours.iter().flat_map(|&(r, g, b)| [r, g, b]).collect();
        table.extend([0, 0, 0]);
        let nearest = (0..1u32 << 15)
            .map(|c| {
                let (r, g, b) = (((c >> 10) & 31) * 8 + 4, ((c >> 5) & 31) * 8 + 4, (c & 31) * 8 + 4);
                let d = |&(pr, pg, pb): &(u8, u8, u8)| {
                    let sq = |a: u32, b: u8| (a as i32 - b as i32).pow(2);
                    sq(r, pr) + sq(g, pg) + sq(b, pb)
                };
                (0..colours.len()).min_by_key(|&k| d(&colours[k])).unwrap_or(0) as u8
            })
            .collect();
        Palette { table, nearest, transparent: colours.len() as u8 }
    }

    /// The palette indices of an RGB picture.
    pub fn indices(&self, rgb: &[u8]) -> Vec<u8> {
        let index = |p: &[u8]| ((p[0] as usize >> 3) << 10) | ((p[1] as usize >> 3) << 5) | (p[2] as usize >> 3);
        rgb.chunks_exact(3).map(|p| self.nearest[index(p)]).collect()
    }

    /// The GIF frame of `current` (`w` x `h` indices): whole, or after `previous` only the
    /// changed rectangle (one pixel when nothing changed), unchanged pixels transparent.
    fn frame(&self, current: &[u8], previous: Option<&[u8]>, (w, h): (usize, usize), delay: u16) -> Frame<'static> {
        let mut frame = Frame { delay, dispose: DisposalMethod::Keep, ..Frame::default() };
        let Some(prev) = previous else {
            frame.width = w as u16;
            frame.height = h as u16;
            frame.buffer = current.to_vec().into();
            return frame;
        };
        let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
        for y in 0..h {
            let (a, b) = (&current[y * w..(y + 1) * w], &prev[y * w..(y + 1) * w]);
            // Perf: most rows are unchanged, and a whole-row comparison is a memcmp.
            if a == b {
                continue;
            }
            if let Some(first) = (0..w).find(|&x| a[x] != b[x]) {
                let last = (0..w).rev().find(|&x| a[x] != b[x]).unwrap_or(first);
                (x0, x1, y0, y1) = (x0.min(first), x1.max(last), y0.min(y), y1.max(y));
            }
        }
        if x0 > x1 {
            (x0, y0, x1, y1) = (0, 0, 0, 0);
        }
        let mut buffer = Vec::with_capacity((x1 - x0 + 1) * (y1 - y0 + 1));
        for y in y0..=y1 {
            let row = y * w;
            buffer.extend((x0..=x1).map(|x| {
                if current[row + x] == prev[row + x] {
                    self.transparent
                } else {
                    current[row + x]
                }
            }));
        }
        (frame.left, frame.top) = (x0 as u16, y0 as u16);
        (frame.width, frame.height) = ((x1 - x0 + 1) as u16, (y1 - y0 + 1) as u16);
        frame.transparent = Some(self.transparent);
        frame.buffer = buffer.into();
        frame
    }
}

/// Writes a looping GIF of `count` frames of `size` px to `writer`, `delay` hundredths of a
/// second each; `draw(k)` gives frame k as RGB. Returns the writer after the trailer.
pub fn write_gif<W: Write>(
    writer: W,
    size: (u32, u32),
    palette: &Palette,
    delay: u16,
    count: usize,
    draw: impl Fn(usize) -> Result<Vec<u8>, WriteError> + Sync,
) -> Result<W, WriteError> {
    let err = |e: gif::EncodingError| WriteError::Animation(e.to_string());
    let (w, h) = (size.0.min(u16::MAX as u32) as usize, size.1.min(u16::MAX as u32) as usize);
    let mut encoder = Encoder::new(writer, w as u16, h as u16, &palette.table).map_err(err)?;
    encoder.set_repeat(Repeat::Infinite).map_err(err)?;
    let mut previous: Option<Vec<u8>> = None;
    for start in (0..count).step_by(CHUNK) {
        let ks: Vec<usize> = (start..count.min(start + CHUNK)).collect();
        let mut indices =
            ks.par_iter().map(|&k| Ok(palette.indices(&draw(k)?))).collect::<Result<Vec<_>, WriteError>>()?;
        let frames: Vec<Frame<'static>> = (0..indices.len())
            .into_par_iter()
            .map(|i| {
                let prev = if i == 0 { previous.as_deref() } else { Some(indices[i - 1].as_slice()) };
                let mut f = palette.frame(&indices[i], prev, (w, h), delay);
                f.make_lzw_pre_encoded();
                f
            })
            .collect();
        for f in &frames {
            encoder.write_lzw_pre_encoded_frame(f).map_err(err)?;
        }
        previous = indices.pop();
    }
    encoder.into_inner().map_err(|e| WriteError::Animation(e.to_string()))
}
