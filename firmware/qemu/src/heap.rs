//! The construction's heap: embedded-alloc's linked-list first-fit allocator over a static arena
//! in RAM (.uninit), counted (allocations, the most bytes handed out at once) and painted (the
//! arena filled with [`PAINT`] before use, so how far into it memory was ever written shows
//! after the run).

use core::alloc::{GlobalAlloc, Layout};
use core::mem::MaybeUninit;
use core::sync::atomic::{AtomicUsize, Ordering};

use embedded_alloc::LlffHeap;

/// The arena's bytes: what construction needs with room to spare. Measured (result.json's
/// `ram.heap_high_water_bytes`): 234 564 bytes for chair-to-stand and 235 964 for the crouch
/// (the plan's parts the image decodes into, its knots read in place from flash, then the
/// controller, boxed, and the estimator; exo-control's lib.rs, "Allocation"): 234 KiB leaves
/// 3 652 bytes (1.5 %) over the larger. Construction allocates the same for the same image, so
/// the margin covers these two motions; a larger image needs its own measurement (scripts/pil
/// fails when the heap runs out).
pub const ARENA_BYTES: usize = 234 * 1024;

/// The byte the arena is painted with.
const PAINT: u8 = 0xa5;

#[link_section = ".uninit.exo_pil_heap"]
static mut ARENA: MaybeUninit<[u32; ARENA_BYTES / 4]> = MaybeUninit::uninit();

/// The global allocator: the heap and its counts.
pub struct CountingHeap {
    heap: LlffHeap,
    allocations: AtomicUsize,
    peak: AtomicUsize,
}

#[global_allocator]
pub static HEAP: CountingHeap =
    CountingHeap { heap: LlffHeap::empty(), allocations: AtomicUsize::new(0), peak: AtomicUsize::new(0) };

fn arena() -> *mut u8 {
    core::ptr::addr_of_mut!(ARENA).cast()
}

impl CountingHeap {
    /// Paints the arena and gives it to the allocator. Call once, before any allocation.
    pub fn init(&self) {
        // SAFETY: the arena is this module's alone, and nothing has been allocated from it yet.
        unsafe {
            core::ptr::write_bytes(arena(), PAINT, ARENA_BYTES);
            self.heap.init(arena() as usize, ARENA_BYTES);
        }
    }

    /// The allocations so far.
    pub fn allocations(&self) -> usize {
        self.allocations.load(Ordering::Relaxed)
    }

    /// The most bytes handed out at once so far.
    pub fn peak(&self) -> usize {
        self.peak.load(Ordering::Relaxed)
    }

    /// How far into the arena memory was ever written: the offset past the highest word that no
    /// longer holds the paint (a first-fit allocator fills the arena from its bottom).
    pub fn high_water(&self) -> usize {
        let words = arena().cast::<u32>();
        let paint = u32::from_ne_bytes([PAINT; 4]);
        (0..ARENA_BYTES / 4)
            .rev()
            // SAFETY: within the arena; volatile, so the scan reads what is in memory.
            .find(|&i| unsafe { words.add(i).read_volatile() } != paint)
            .map_or(0, |i| 4 * (i + 1))
    }
}

// SAFETY: every call goes to the heap, which is a sound allocator; the counts only observe.
unsafe impl GlobalAlloc for CountingHeap {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = self.heap.alloc(layout);
        self.allocations.fetch_add(1, Ordering::Relaxed);
        self.peak.fetch_max(self.heap.used(), Ordering::Relaxed);
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        self.heap.dealloc(ptr, layout);
    }
}
