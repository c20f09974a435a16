//! Reading a Cortex-M image (a 32-bit little-endian ELF) with the `object` crate:
//! its sections and its symbol names, reduced to what the budget needs.

use object::elf::{SHF_ALLOC, SHT_NOBITS};
use object::read::elf::{ElfFile32, SectionHeader};
use object::{LittleEndian, Object, ObjectSection, ObjectSymbol};

/// One section header.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    pub name: String,
    /// Load address.
    pub addr: u64,
    /// Size [bytes].
    pub size: u64,
    /// `SHF_ALLOC`: occupies memory on the target.
    pub alloc: bool,
    /// `SHT_NOBITS`: no contents in the file (`.bss`, `.uninit`).
    pub nobits: bool,
}

/// The sections and the symbol-table names of an image.
#[derive(Debug)]
pub struct Image {
    pub sections: Vec<Section>,
    pub symbols: Vec<String>,
}

/// Parses `bytes` as a 32-bit little-endian ELF.
pub fn read(bytes: &[u8]) -> Result<Image, String> {
    let file = ElfFile32::<LittleEndian>::parse(bytes)
        .map_err(|e| format!("not a 32-bit little-endian ELF (a Cortex-M image): {e}"))?;
    let sections = file
        .sections()
        .map(|s| {
            let header = s.elf_section_header();
            Ok(Section {
                name: s.name().map_err(|e| e.to_string())?.to_owned(),
                addr: s.address(),
                size: s.size(),
                alloc: header.sh_flags(LittleEndian).contains(SHF_ALLOC),
                nobits: header.sh_type(LittleEndian) == SHT_NOBITS,
            })
        })
        .collect::<Result<_, String>>()?;
    let symbols = file
        .symbols()
        .map(|s| s.name().map(str::to_owned).map_err(|e| e.to_string()))
        .collect::<Result<_, String>>()?;
    Ok(Image { sections, symbols })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fw::fixture::cortex_m_image;

    #[test]
    fn reads_section_headers_and_symbol_names() {
        let image = read(&cortex_m_image(1000, 920, &["main", "TIM7"])).unwrap();
        let find = |name: &str| image.sections.iter().find(|s| s.name == name).unwrap();
        let text = find(".text");
        assert_eq!(
            (text.addr, text.size, text.alloc, text.nobits),
            (0x0800_0188, 1000, true, false)
        );
        let bss = find(".bss");
        assert_eq!(
            (bss.addr, bss.size, bss.alloc, bss.nobits),
            (0x2000_0048, 920, true, true)
        );
        assert!(!find(".debug_info").alloc);
        assert!(
            image.symbols.iter().any(|s| s == "main"),
            "{:?}",
            image.symbols
        );
        assert!(
            image.symbols.iter().any(|s| s == "TIM7"),
            "{:?}",
            image.symbols
        );
    }

    #[test]
    fn rejects_what_is_not_a_32_bit_little_endian_elf() {
        assert!(read(b"not an elf").is_err());
        let mut wide = cortex_m_image(10, 10, &[]);
        wide[4] = 2; // ELFCLASS64
        assert!(read(&wide).is_err());
        let mut big_endian = cortex_m_image(10, 10, &[]);
        big_endian[5] = 2; // ELFDATA2MSB
        assert!(read(&big_endian).is_err());
        let whole = cortex_m_image(10, 10, &[]);
        assert!(read(&whole[..100]).is_err(), "truncated");
    }
}
