//! Small ELF images for the tests, written with `object`'s ELF builder.

use object::Endianness;
use object::build::elf::{Builder, SectionData};
use object::elf::{
    EM_ARM, ET_EXEC, SHF_ALLOC, SHF_EXECINSTR, SHF_WRITE, SHT_NOBITS, SHT_PROGBITS, SHT_STRTAB,
    SHT_SYMTAB, STB_GLOBAL, STT_FUNC, SectionFlags, SectionType,
};

/// A section of a fixture: name, type, flags, load address, size [bytes].
pub type Spec = (&'static str, SectionType, SectionFlags, u64, u64);

pub const PROGBITS: SectionType = SHT_PROGBITS;
pub const NOBITS: SectionType = SHT_NOBITS;
pub const ALLOC: SectionFlags = SHF_ALLOC;

/// A 32-bit little-endian ARM executable with `sections` (contents 0xAA), and a
/// symbol table holding `symbols`.
pub fn elf32(sections: &[Spec], symbols: &[&str]) -> Vec<u8> {
    let mut b = Builder::new(Endianness::Little, false);
    b.header.e_type = ET_EXEC;
    b.header.e_machine = EM_ARM;
    for &(name, kind, flags, addr, size) in sections {
        let s = b.sections.add();
        s.name = name.into();
        s.sh_type = kind;
        s.sh_flags = flags;
        s.sh_addr = addr;
        s.sh_addralign = 4;
        s.data = if kind == SHT_NOBITS {
            SectionData::UninitializedData(size)
        } else {
            SectionData::Data(vec![0xAA; size as usize].into())
        };
    }
    let strtab = b.sections.add();
    strtab.name = ".strtab".into();
    strtab.sh_type = SHT_STRTAB;
    strtab.sh_addralign = 1;
    strtab.data = SectionData::String;
    let strtab = strtab.id();
    let symtab = b.sections.add();
    symtab.name = ".symtab".into();
    symtab.sh_type = SHT_SYMTAB;
    symtab.sh_addralign = 4;
    symtab.sh_link_section = Some(strtab);
    symtab.data = SectionData::Symbol;
    let shstrtab = b.sections.add();
    shstrtab.name = ".shstrtab".into();
    shstrtab.sh_type = SHT_STRTAB;
    shstrtab.sh_addralign = 1;
    shstrtab.data = SectionData::SectionString;
    for &name in symbols {
        let sym = b.symbols.add();
        sym.name = name.as_bytes().to_vec().into();
        sym.set_st_info(STB_GLOBAL, STT_FUNC);
    }
    let mut bytes = Vec::new();
    b.write(&mut bytes).expect("a fixture image is valid");
    bytes
}

/// The board image's shape: vector table and code in flash, `.data` and `.bss` in
/// SRAM, `.defmt` and debug info not loaded.
pub fn cortex_m_image(text: u64, bss: u64, symbols: &[&str]) -> Vec<u8> {
    let none = SectionFlags(0);
    elf32(
        &[
            (".vector_table", PROGBITS, ALLOC, 0x0800_0000, 392),
            (".text", PROGBITS, ALLOC | SHF_EXECINSTR, 0x0800_0188, text),
            (".data", PROGBITS, ALLOC | SHF_WRITE, 0x2000_0000, 72),
            (".bss", NOBITS, ALLOC | SHF_WRITE, 0x2000_0048, bss),
            (".defmt", PROGBITS, none, 0, 25),
            (".debug_info", PROGBITS, none, 0, 300),
        ],
        symbols,
    )
}
