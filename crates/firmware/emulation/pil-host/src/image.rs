//! Facts read from a PIL image (an ELF file).

use object::{Object, ObjectSymbol};
use std::path::Path;

/// Entry addresses of the probe markers (Thumb bit cleared).
#[derive(Clone, Copy, Debug)]
pub struct Markers {
    /// `pil_probe_begin`.
    pub begin: u64,
    /// `pil_probe_end`.
    pub end: u64,
}

/// Finds the probe markers in `image`.
pub fn markers(image: &Path) -> Result<Markers, String> {
    let bytes =
        std::fs::read(image).map_err(|e| format!("cannot read image {}: {e}", image.display()))?;
    let file = object::File::parse(&*bytes)
        .map_err(|e| format!("{} is not an ELF image: {e}", image.display()))?;
    let find = |name: &str| {
        file.symbols()
            .find(|s| s.name() == Ok(name))
            // Thumb function symbols have bit 0 set; instructions start at even addresses.
            .map(|s| s.address() & !1)
            .ok_or_else(|| format!("{} has no symbol `{name}`", image.display()))
    };
    Ok(Markers {
        begin: find("pil_probe_begin")?,
        end: find("pil_probe_end")?,
    })
}
