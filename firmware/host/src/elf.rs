//! What the firmware's ELF takes of the board's memory, from its headers: flash is every byte
//! loaded from the file (the loadable segments' file bytes: vectors, code, read-only data with
//! the image, and .data's initial values), static RAM every writable allocated section (.data,
//! .bss and .uninit with the heap arena). And whether any software floating-point routine of the
//! arithmetic is linked (the FPU does it all when none is).

/// The arithmetic's software routines (compiler-builtins' names, EABI and libgcc): a build for
/// the plain target, without `-C target-cpu=cortex-m7`, links these for its f64 operations.
const SOFT_FLOAT: [&str; 14] = [
    "__aeabi_dadd",
    "__aeabi_dsub",
    "__aeabi_drsub",
    "__aeabi_dmul",
    "__aeabi_ddiv",
    "__aeabi_dcmpeq",
    "__aeabi_dcmplt",
    "__aeabi_dcmpun",
    "__aeabi_f2d",
    "__aeabi_d2f",
    "__adddf3",
    "__subdf3",
    "__muldf3",
    "__divdf3",
];

/// The four operations whose software routines mean the FPU does not do f64 arithmetic (a
/// build without `-C target-cpu=cortex-m7`).
pub const SOFT_ARITHMETIC: [&str; 8] =
    ["__aeabi_dadd", "__aeabi_dsub", "__aeabi_dmul", "__aeabi_ddiv", "__adddf3", "__subdf3", "__muldf3", "__divdf3"];

/// The memory an ELF takes.
#[derive(Debug, Clone, Default)]
pub struct Footprint {
    /// Flash bytes: the loadable segments' file bytes.
    pub flash_bytes: u64,
    /// Static RAM bytes: the writable allocated sections.
    pub static_ram_bytes: u64,
    /// Each allocated section: name, address, bytes, writable.
    pub sections: Vec<(String, u64, u64, bool)>,
    /// The software floating-point routines linked.
    pub soft_float: Vec<String>,
}

fn u16_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from(u16::from_le_bytes(b.get(at..at + 2)?.try_into().ok()?)))
}

fn u32_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?)))
}

fn name_at(b: &[u8], strtab: usize, at: u64) -> Option<String> {
    let start = strtab + usize::try_from(at).ok()?;
    let end = start + b.get(start..)?.iter().position(|&c| c == 0)?;
    Some(String::from_utf8_lossy(&b[start..end]).into_owned())
}

/// The footprint of a 32-bit little-endian ELF, `None` if it is not one or is cut short.
pub fn footprint(b: &[u8]) -> Option<Footprint> {
    if b.get(..6)? != b"\x7fELF\x01\x01" {
        return None;
    }
    let (phoff, shoff) = (u32_at(b, 0x1c)? as usize, u32_at(b, 0x20)? as usize);
    let (phsize, phnum) = (u16_at(b, 0x2a)? as usize, u16_at(b, 0x2c)? as usize);
    let (shsize, shnum, shstrndx) = (u16_at(b, 0x2e)? as usize, u16_at(b, 0x30)? as usize, u16_at(b, 0x32)? as usize);
    let mut fp = Footprint::default();
    for i in 0..phnum {
        let p = phoff + i * phsize;
        // PT_LOAD: its file bytes are what a programmer writes to flash.
        if u32_at(b, p)? == 1 {
            fp.flash_bytes += u32_at(b, p + 16)?;
        }
    }
    let section = |i: usize| shoff + i * shsize;
    let shstr = u32_at(b, section(shstrndx) + 16)? as usize;
    let mut symtab = None;
    for i in 0..shnum {
        let s = section(i);
        let (kind, flags, addr, size) = (u32_at(b, s + 4)?, u32_at(b, s + 8)?, u32_at(b, s + 12)?, u32_at(b, s + 20)?);
        if kind == 2 {
            symtab = Some(s);
        }
        // SHF_ALLOC (2), SHF_WRITE (1).
        if flags & 2 != 0 && size > 0 {
            let writable = flags & 1 != 0;
            if writable {
                fp.static_ram_bytes += size;
            }
            fp.sections.push((name_at(b, shstr, u32_at(b, s)?)?, addr, size, writable));
        }
    }
    if let Some(s) = symtab {
        let (off, size, link) = (u32_at(b, s + 16)? as usize, u32_at(b, s + 20)? as usize, u32_at(b, s + 24)? as usize);
        let strtab = u32_at(b, section(link) + 16)? as usize;
        for e in (off..off + size).step_by(16) {
            let name = name_at(b, strtab, u32_at(b, e)?)?;
            // Defined (a section index) functions (STT_FUNC = 2).
            if b.get(e + 12)? & 0xf == 2 && u16_at(b, e + 14)? != 0 && SOFT_FLOAT.contains(&name.as_str()) {
                fp.soft_float.push(name);
            }
        }
        fp.soft_float.sort();
        fp.soft_float.dedup();
    }
    Some(fp)
}
