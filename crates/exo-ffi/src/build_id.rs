//! [`exo_build_id`]: which compilation of the library is linked, for a firmware's logs and for
//! the tests, which must link the C program against the static library of their own build
//! (the workspace's target directory may hold several, one per feature set).

use core::any::TypeId;
use core::hash::{Hash, Hasher};

/// FNV-1a over what `TypeId` hashes: no_std, no allocation.
struct Fnv(u64);

impl Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// An identifier of this compilation of the library: equal for the static library and the
/// Rust library of one build, different (but for a 2^-64 chance) between builds with other
/// features, dependencies or compiler. Not stable across builds; not a version.
#[no_mangle]
pub extern "C" fn exo_build_id() -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    TypeId::of::<crate::controller::State>().hash(&mut h);
    h.finish()
}
