//! The GIF's LZW compression of one frame's palette indices (GIF89a, appendix F: variable
//! code width from `min_code_size + 1` to 12 bits, clear and end codes, LSB-first packing).
//! Written for the animation's frames, whose changed rectangles are mostly long runs of the
//! transparent index: the dictionary is a dense child table (one lookup a pixel, no hashing)
//! and a run of one index walks the chain of that index's strings already in the dictionary
//! in one step. Perf: the general encoder (weezl, through the gif crate) took about 7 % of an
//! `exo-sim stand` run; this one a fraction of that (benches/README.md, "The animation").

/// The widest code.
const MAX_WIDTH: u32 = 12;
/// Codes a table holds.
const MAX_CODES: usize = 1 << MAX_WIDTH;
/// No child (a code the table never assigns to a child: the clear code is below every child).
const NONE: u16 = 0;

/// Packs codes LSB first.
struct Bits {
    out: Vec<u8>,
    acc: u64,
    n: u32,
}

impl Bits {
    fn put(&mut self, code: u16, width: u32) {
        self.acc |= u64::from(code) << self.n;
        self.n += width;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }

    fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }
}

/// The LZW data of `indices` (each below `1 << min_code_size`) as the gif crate's
/// pre-encoded frame buffer: the minimum code size, then the packed codes.
pub fn encode(indices: &[u8], min_code_size: u8) -> Vec<u8> {
    let min = u32::from(min_code_size.clamp(2, 8));
    let symbols = 1usize << min;
    let (clear, end) = (symbols as u16, symbols as u16 + 1);
    // children[code * symbols + s]: the code of string(code) + s, or NONE.
    let mut children = vec![NONE; MAX_CODES * symbols];
    // run[s][k]: the code of k + 1 copies of symbol s (run[s][0] = s), as far as the table has
    // them; each grows by one whenever its longest string is extended by s.
    let mut run: Vec<Vec<u16>> = (0..symbols).map(|s| vec![s as u16]).collect();
    let mut bits = Bits { out: Vec::with_capacity(indices.len() / 4 + 16), acc: 0, n: 0 };
    bits.out.push(min as u8);
    let mut width = min + 1;
    let mut next = usize::from(end) + 1;
    bits.put(clear, width);
    let Some((&first, _)) = indices.split_first() else {
        bits.put(end, width);
        return bits.finish();
    };
    let mut prefix = u16::from(first) & (clear - 1);
    // The length of prefix's string if it is a run of `first`'s symbol, else 0.
    let mut run_len = 1usize;
    let mut i = 1;
    while i < indices.len() {
        let s = usize::from(indices[i]) & (symbols - 1);
        // A run of the prefix's own symbol: jump along the chain the table already holds.
        if run_len > 0 && s == usize::from(indices[i - 1]) {
            let chain = &run[s];
            let room = chain.len() - run_len;
            let same = indices[i..].iter().take(room).take_while(|&&x| usize::from(x) == s).count();
            if same > 0 {
                run_len += same;
                prefix = chain[run_len - 1];
                i += same;
                continue;
            }
        }
        let child = children[usize::from(prefix) * symbols + s];
        if child != NONE {
            prefix = child;
            run_len = 0;
            i += 1;
            continue;
        }
        bits.put(prefix, width);
        if next < MAX_CODES {
            children[usize::from(prefix) * symbols + s] = next as u16;
            // The run chain of s grows when its longest string gains one more s.
            if run_len > 0 && run_len == run[s].len() && usize::from(indices[i - 1]) == s {
                run[s].push(next as u16);
            }
            next += 1;
            if next > (1 << width) && width < MAX_WIDTH {
                width += 1;
            }
        }
        if next == MAX_CODES {
            bits.put(clear, width);
            children.iter_mut().for_each(|c| *c = NONE);
            run.iter_mut().enumerate().for_each(|(k, r)| {
                r.clear();
                r.push(k as u16);
            });
            width = min + 1;
            next = usize::from(end) + 1;
        }
        prefix = s as u16;
        run_len = 1;
        i += 1;
    }
    bits.put(prefix, width);
    if next == (1 << width) && width < MAX_WIDTH {
        width += 1;
    }
    bits.put(end, width);
    bits.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `indices` through a whole GIF (one `w` x `h` frame) and the gif crate's decoder.
    fn round_trip(indices: &[u8], (w, h): (u16, u16), min_code_size: u8) -> Vec<u8> {
        let colours = 1usize << min_code_size;
        let palette: Vec<u8> = (0..colours).flat_map(|c| [c as u8, 0, 0]).collect();
        let mut bytes = Vec::new();
        {
            let mut enc = gif::Encoder::new(&mut bytes, w, h, &palette).expect("encoder");
            let frame =
                gif::Frame { width: w, height: h, buffer: encode(indices, min_code_size).into(), ..Default::default() };
            enc.write_lzw_pre_encoded_frame(&frame).expect("frame");
        }
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::Indexed);
        let mut decoder = options.read_info(bytes.as_slice()).expect("header");
        decoder.read_next_frame().expect("decodes").expect("a frame").buffer.to_vec()
    }

    #[test]
    fn frames_decode_to_their_indices() {
        // Long runs (the table fills and clears many times), short runs, noise, a run of the
        // largest index, and the edge cases of one pixel and a width change at the end.
        let mut state = 12345u64;
        let mut noise = |n: u64| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) % n
        };
        let (w, h) = (400u16, 300u16);
        let mut picture = vec![22u8; w as usize * h as usize];
        for (k, p) in picture.iter_mut().enumerate() {
            if k % 997 < 40 || noise(50) == 0 {
                *p = noise(23) as u8;
            }
        }
        assert_eq!(round_trip(&picture, (w, h), 5), picture);
        let runs: Vec<u8> = (0..60_000u32).map(|k| ((k / 700) % 3) as u8 + 20).collect();
        assert_eq!(round_trip(&runs, (300, 200), 5), runs);
        let noisy: Vec<u8> = (0..50_000).map(|_| noise(32) as u8).collect();
        assert_eq!(round_trip(&noisy, (250, 200), 5), noisy);
        assert_eq!(round_trip(&[31u8; 4096], (64, 64), 5), vec![31u8; 4096]);
        assert_eq!(round_trip(&[3], (1, 1), 2), vec![3]);
        for n in 1..200usize {
            let v: Vec<u8> = (0..n).map(|k| (k * 7 % 4) as u8).collect();
            assert_eq!(round_trip(&v, (n as u16, 1), 2), v, "{n} pixels");
        }
    }
}
