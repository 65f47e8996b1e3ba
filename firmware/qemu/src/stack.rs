//! The stack's high-water mark: cortex-m-rt (`paint-stack`) fills the region between the
//! statics' end (`_stack_end`) and the top of RAM (`_stack_start`) with its paint before `main`;
//! the stack grows down from the top, so the lowest word that lost the paint marks how deep it
//! ever went. [`repaint`] paints the free part again, so the ticks' depth is measured apart
//! from construction's.

use cortex_m_rt::STACK_PAINT_VALUE;

extern "C" {
    static _stack_start: u32;
    static _stack_end: u32;
}

/// The region's bottom and top addresses.
fn region() -> (usize, usize) {
    (core::ptr::addr_of!(_stack_end) as usize, core::ptr::addr_of!(_stack_start) as usize)
}

/// The region's bytes.
pub fn region_bytes() -> usize {
    let (bottom, top) = region();
    top - bottom
}

/// The bytes of the region used since the last paint, from its top.
pub fn high_water() -> usize {
    let (bottom, top) = region();
    let words = bottom as *const u32;
    (0..(top - bottom) / 4)
        // SAFETY: within the painted region; volatile, so the scan reads what is in memory.
        .find(|&i| unsafe { words.add(i).read_volatile() } != STACK_PAINT_VALUE)
        .map_or(0, |i| top - (bottom + 4 * i))
}

/// The bytes below the stack pointer left alone by [`repaint`] (its own frame's calls).
const MARGIN: usize = 256;

/// Paints the region again from its bottom to just below the stack pointer: the stack above
/// it is in use, the rest is free.
#[inline(never)]
pub fn repaint() {
    let (bottom, _) = region();
    let sp = cortex_m::register::msp::read() as usize;
    let words = bottom as *mut u32;
    for i in 0..(sp - MARGIN - bottom) / 4 {
        // SAFETY: below the stack pointer and its margin, within the region: free memory.
        unsafe { words.add(i).write_volatile(STACK_PAINT_VALUE) };
    }
}
