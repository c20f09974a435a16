//! Board firmware steps: the STM32F405 wheel driver (`crates/firmware/board-stm32f405`)
//! and its host-testable crates (`app`, `protocol`), and `cargo xtask fw`, which builds
//! the image in release and checks its flash and RAM use against the budget.
//!
//! The board is built from its own folder: cargo reads `.cargo/config.toml` by
//! directory, and the board's (target `thumbv7em-none-eabihf`, runner `probe-rs run`)
//! overrides the firmware workspace's QEMU runner only there. Every board step passes
//! `--target-dir target`, i.e. `board-stm32f405/target`, so the image path below holds
//! even when the caller has set `CARGO_TARGET_DIR`.

use crate::steps::{self, Step};
use std::path::Path;
use std::process::{Command, ExitCode};

/// The firmware workspace, relative to the repository root.
const FIRMWARE: &str = "crates/firmware";
/// The board package's folder, relative to the repository root.
const BOARD: &str = "crates/firmware/board-stm32f405";
/// The release image, relative to [`BOARD`].
const IMAGE: &str = "target/thumbv7em-none-eabihf/release/ndo-smc-board-stm32f405";

/// Flash budget [bytes]: code, read-only data and the initial values of `.data`.
const FLASH_BUDGET: u64 = 64 * 1024;
/// RAM budget [bytes]: statically allocated `.data`, `.bss` and `.uninit` (the stack
/// takes the rest of the 128 KiB and is not counted).
const RAM_BUDGET: u64 = 16 * 1024;
/// The STM32F405's flash and SRAM address ranges (`memory-stm32f405.x`).
const FLASH_RANGE: (u64, u64) = (0x0800_0000, 0x0810_0000);
const RAM_RANGE: (u64, u64) = (0x2000_0000, 0x2002_0000);
/// Symbols that exist only when something allocates (a global allocator, or `alloc`
/// linked in).
const HEAP_SYMBOLS: [&str; 4] = [
    "__rust_alloc",
    "__rg_alloc",
    "__rust_alloc_error_handler",
    "__rust_no_alloc_shim_is_unstable",
];

const USAGE: &str = "usage: cargo xtask fw [--control-hz HZ]   (HZ in 10..=10000, default 1000)";

/// `cargo xtask fw [--control-hz HZ]`: builds the board firmware in release (at
/// control rate `HZ`, through `NDO_SMC_CONTROL_HZ`), prints its flash and RAM use and
/// fails if either is over budget or anything allocates.
pub fn fw(args: &[String]) -> ExitCode {
    let control_hz = match parse_args(args) {
        Ok(hz) => hz,
        Err(e) => {
            eprintln!("xtask fw: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let dir = steps::repo_root().join(BOARD);
    let mut build = Command::new("cargo");
    build
        .args(["build", "--release", "--target-dir", "target"])
        .current_dir(&dir);
    match control_hz {
        Some(hz) => build.env("NDO_SMC_CONTROL_HZ", hz.to_string()),
        None => build.env_remove("NDO_SMC_CONTROL_HZ"),
    };
    eprintln!(
        "==> [fw] cargo build --release --target-dir target (in {BOARD}, {} Hz)",
        control_hz.unwrap_or(1000)
    );
    match build.status() {
        Ok(s) if s.success() => {}
        Ok(s) => {
            eprintln!("xtask fw: the board build failed ({s})");
            return ExitCode::FAILURE;
        }
        Err(e) => {
            eprintln!("xtask fw: could not start cargo: {e}");
            return ExitCode::FAILURE;
        }
    }
    let path = dir.join(IMAGE);
    match measure(&path) {
        Ok(usage) => {
            print!("{}", usage.report(&format!("{BOARD}/{IMAGE}")));
            let over = usage.over_budget();
            if over.is_empty() {
                println!("fw: within budget");
                ExitCode::SUCCESS
            } else {
                for problem in &over {
                    eprintln!("xtask fw: {problem}");
                }
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("xtask fw: {}: {e}", path.display());
            ExitCode::FAILURE
        }
    }
}

/// The board steps for `cargo xtask test`: formatting and clippy of the three crates
/// (host and thumb), the host tests of `app` and `protocol`, and the release image at
/// 1 kHz and 10 kHz within budget.
pub fn fw_steps() -> Vec<Step> {
    let host_crates = ["--package", "ndo-smc-app", "--package", "ndo-smc-protocol"];
    let with = |head: &[&'static str], tail: &[&'static str]| -> Vec<&'static str> {
        let mut v = head.to_vec();
        v.extend_from_slice(tail);
        v
    };
    vec![
        firmware(
            "board: formatting (app, protocol, board-stm32f405)",
            &[
                "fmt",
                "--check",
                "--package",
                "ndo-smc-app",
                "--package",
                "ndo-smc-protocol",
                "--package",
                "ndo-smc-board-stm32f405",
            ],
        ),
        firmware(
            "board: clippy, app and protocol on the host (all features, warnings denied)",
            &with(
                &["clippy", "--target-dir", "target"],
                &with(
                    &host_crates,
                    &["--all-targets", "--all-features", "--", "-D", "warnings"],
                ),
            ),
        ),
        firmware(
            "board: clippy, app and protocol for thumbv7em-none-eabihf (defmt)",
            &with(
                &["clippy", "--target-dir", "target"],
                &with(
                    &host_crates,
                    &[
                        "--target",
                        "thumbv7em-none-eabihf",
                        "--features",
                        "ndo-smc-app/defmt,ndo-smc-protocol/defmt",
                        "--",
                        "-D",
                        "warnings",
                    ],
                ),
            ),
        ),
        firmware(
            "board: host tests (app: encoder wrap, timeout ramp, latches, saturation; protocol)",
            &with(&["test", "--target-dir", "target"], &host_crates),
        ),
        Step::new(
            "board: clippy, STM32F405 firmware (release, warnings denied)",
            "cargo",
            &[
                "clippy",
                "--release",
                "--target-dir",
                "target",
                "--",
                "-D",
                "warnings",
            ],
        )
        .in_dir(BOARD),
        Step::new(
            "board: release image at 10 kHz within the flash/RAM budget",
            "cargo",
            &["xtask", "fw", "--control-hz", "10000"],
        ),
        Step::new(
            "board: release image at 1 kHz within the flash/RAM budget",
            "cargo",
            &["xtask", "fw"],
        ),
    ]
}

/// A cargo step in the firmware workspace.
fn firmware(name: &str, args: &[&str]) -> Step {
    Step::new(name, "cargo", args).in_dir(FIRMWARE)
}

/// `--control-hz HZ` or nothing.
fn parse_args(args: &[String]) -> Result<Option<u32>, String> {
    match args {
        [] => Ok(None),
        [flag, value] if flag == "--control-hz" => match value.parse::<u32>() {
            Ok(hz) if (10..=10_000).contains(&hz) => Ok(Some(hz)),
            _ => Err(format!(
                "--control-hz: `{value}` is not a rate in 10..=10000 Hz"
            )),
        },
        [other, ..] => Err(format!("unexpected argument `{other}`")),
    }
}

/// Reads the image and adds up its sections.
fn measure(path: &Path) -> Result<Usage, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let sections = elf::sections(&bytes)?;
    let heap_symbols = elf::symbols(&bytes)?
        .into_iter()
        .filter(|s| HEAP_SYMBOLS.contains(&s.as_str()))
        .collect();
    Ok(Usage::of(&sections, heap_symbols))
}

/// Flash and RAM use of an image, section by section.
#[derive(Debug, PartialEq)]
struct Usage {
    /// Allocated sections with contents: stored in flash (`.data` too, as its initial
    /// values) [(name, bytes)].
    flash: Vec<(String, u64)>,
    /// Allocated sections placed in SRAM [(name, bytes)].
    ram: Vec<(String, u64)>,
    /// Allocated sections outside both ranges (a memory-map mistake).
    stray: Vec<(String, u64)>,
    /// Allocator symbols found.
    heap_symbols: Vec<String>,
}

impl Usage {
    fn of(sections: &[elf::Section], heap_symbols: Vec<String>) -> Self {
        let in_range = |addr: u64, (lo, hi): (u64, u64)| (lo..hi).contains(&addr);
        let mut usage = Usage {
            flash: vec![],
            ram: vec![],
            stray: vec![],
            heap_symbols,
        };
        for s in sections.iter().filter(|s| s.alloc && s.size > 0) {
            let entry = (s.name.clone(), s.size);
            if !s.nobits {
                usage.flash.push(entry.clone());
            }
            if in_range(s.addr, RAM_RANGE) {
                usage.ram.push(entry);
            } else if !in_range(s.addr, FLASH_RANGE) {
                usage.stray.push(entry);
            }
        }
        usage
    }

    fn flash_bytes(&self) -> u64 {
        self.flash.iter().map(|(_, n)| n).sum()
    }

    fn ram_bytes(&self) -> u64 {
        self.ram.iter().map(|(_, n)| n).sum()
    }

    /// Everything that breaks the budget, as sentences.
    fn over_budget(&self) -> Vec<String> {
        let mut problems = vec![];
        if self.flash_bytes() > FLASH_BUDGET {
            problems.push(format!(
                "flash {} B is over the {} B budget",
                self.flash_bytes(),
                FLASH_BUDGET
            ));
        }
        if self.ram_bytes() > RAM_BUDGET {
            problems.push(format!(
                "RAM {} B is over the {} B budget",
                self.ram_bytes(),
                RAM_BUDGET
            ));
        }
        for (name, size) in &self.stray {
            problems.push(format!(
                "section {name} ({size} B) is outside flash and SRAM"
            ));
        }
        if !self.heap_symbols.is_empty() {
            problems.push(format!(
                "the image allocates (no heap allowed): {}",
                self.heap_symbols.join(", ")
            ));
        }
        problems
    }

    fn report(&self, image: &str) -> String {
        let list = |v: &[(String, u64)]| {
            v.iter()
                .map(|(n, s)| format!("{n} {s}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let line = |what: &str, used: u64, budget: u64, parts: &str| {
            format!(
                "  {what:<5} {used:>6} B = {:>5.1} KiB of {:>2} KiB ({:>4.1} %)  [{parts}]\n",
                used as f64 / 1024.0,
                budget / 1024,
                100.0 * used as f64 / budget as f64
            )
        };
        let mut out = format!("fw: {image}\n");
        out += &line(
            "flash",
            self.flash_bytes(),
            FLASH_BUDGET,
            &list(&self.flash),
        );
        out += &line("RAM", self.ram_bytes(), RAM_BUDGET, &list(&self.ram));
        out += &format!(
            "  heap  {}\n",
            if self.heap_symbols.is_empty() {
                "none (no allocator symbols)".to_owned()
            } else {
                self.heap_symbols.join(", ")
            }
        );
        out
    }
}

/// Just enough of a 32-bit little-endian ELF reader for section sizes and symbol names.
mod elf {
    /// One section header, reduced to what the budget needs.
    #[derive(Debug, Clone, PartialEq)]
    pub struct Section {
        pub name: String,
        pub addr: u64,
        pub size: u64,
        /// `SHF_ALLOC`: occupies memory on the target.
        pub alloc: bool,
        /// `SHT_NOBITS`: no contents in the file (`.bss`, `.uninit`).
        pub nobits: bool,
        kind: u32,
        offset: usize,
        link: usize,
    }

    const SHT_SYMTAB: u32 = 2;
    const SHT_NOBITS: u32 = 8;
    const SHF_ALLOC: u32 = 2;
    const SECTION_HEADER: usize = 40;
    const SYMBOL: usize = 16;

    fn u16_at(b: &[u8], at: usize) -> Result<u16, String> {
        b.get(at..at + 2)
            .and_then(|s| s.try_into().ok())
            .map(u16::from_le_bytes)
            .ok_or_else(|| format!("truncated ELF (u16 at {at})"))
    }

    fn u32_at(b: &[u8], at: usize) -> Result<u32, String> {
        b.get(at..at + 4)
            .and_then(|s| s.try_into().ok())
            .map(u32::from_le_bytes)
            .ok_or_else(|| format!("truncated ELF (u32 at {at})"))
    }

    fn c_str(b: &[u8], at: usize) -> Result<String, String> {
        let rest = b.get(at..).ok_or("string offset past the end")?;
        let end = rest
            .iter()
            .position(|&c| c == 0)
            .ok_or("unterminated string")?;
        Ok(String::from_utf8_lossy(&rest[..end]).into_owned())
    }

    /// Every section header, with names from the section-name string table.
    pub fn sections(b: &[u8]) -> Result<Vec<Section>, String> {
        if b.get(..4) != Some(b"\x7fELF") {
            return Err("not an ELF file".into());
        }
        if b.get(4) != Some(&1) || b.get(5) != Some(&1) {
            return Err("not a 32-bit little-endian ELF (expected a Cortex-M image)".into());
        }
        let shoff = u32_at(b, 0x20)? as usize;
        let shentsize = u16_at(b, 0x2E)? as usize;
        let shnum = u16_at(b, 0x30)? as usize;
        let shstrndx = u16_at(b, 0x32)? as usize;
        if shentsize != SECTION_HEADER {
            return Err(format!("section header size {shentsize}, expected 40"));
        }
        let mut raw = Vec::with_capacity(shnum);
        for i in 0..shnum {
            let h = shoff + i * SECTION_HEADER;
            raw.push((
                u32_at(b, h)? as usize,
                Section {
                    name: String::new(),
                    kind: u32_at(b, h + 4)?,
                    alloc: u32_at(b, h + 8)? & SHF_ALLOC != 0,
                    addr: u64::from(u32_at(b, h + 12)?),
                    offset: u32_at(b, h + 16)? as usize,
                    size: u64::from(u32_at(b, h + 20)?),
                    link: u32_at(b, h + 24)? as usize,
                    nobits: false,
                },
            ));
        }
        let names_at = raw
            .get(shstrndx)
            .map(|(_, s)| s.offset)
            .ok_or("no section-name table")?;
        raw.into_iter()
            .map(|(name, mut s)| {
                s.name = c_str(b, names_at + name)?;
                s.nobits = s.kind == SHT_NOBITS;
                Ok(s)
            })
            .collect()
    }

    /// The names of every symbol in the symbol table (empty if the image has none).
    pub fn symbols(b: &[u8]) -> Result<Vec<String>, String> {
        let sections = sections(b)?;
        let Some(table) = sections.iter().find(|s| s.kind == SHT_SYMTAB) else {
            return Ok(vec![]);
        };
        let strings = sections
            .get(table.link)
            .ok_or("symbol table without string table")?
            .offset;
        (0..table.size as usize / SYMBOL)
            .map(|i| c_str(b, strings + u32_at(b, table.offset + i * SYMBOL)? as usize))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Builds a minimal ELF32 LE image: the null section, then `(name, type, flags,
    /// addr, size)` sections, a symbol table with `symbols`, and the name tables.
    fn image(sections: &[(&str, u32, u32, u32, u32)], symbols: &[&str]) -> Vec<u8> {
        let mut shstr = vec![0u8];
        let mut strtab = vec![0u8];
        fn name(table: &mut Vec<u8>, s: &str) -> u32 {
            let at = table.len() as u32;
            table.extend_from_slice(s.as_bytes());
            table.push(0);
            at
        }
        let mut symtab = vec![0u8; 16]; // symbol 0 is null
        for s in symbols {
            let at = name(&mut strtab, s);
            let mut entry = [0u8; 16];
            entry[..4].copy_from_slice(&at.to_le_bytes());
            symtab.extend_from_slice(&entry);
        }
        let mut headers: Vec<[u32; 10]> = vec![[0; 10]];
        let mut body = vec![0u8; 52]; // the ELF header, filled in below
        for (n, kind, flags, addr, size) in sections {
            let nm = name(&mut shstr, n);
            let offset = body.len() as u32;
            if *kind != 8 {
                body.extend(std::iter::repeat_n(0xAA, *size as usize));
            }
            headers.push([nm, *kind, *flags, *addr, offset, *size, 0, 0, 4, 0]);
        }
        let strtab_index = headers.len() as u32 + 1;
        let nm = name(&mut shstr, ".symtab");
        headers.push([
            nm,
            2,
            0,
            0,
            body.len() as u32,
            symtab.len() as u32,
            strtab_index,
            0,
            4,
            16,
        ]);
        body.extend_from_slice(&symtab);
        let nm = name(&mut shstr, ".strtab");
        headers.push([
            nm,
            3,
            0,
            0,
            body.len() as u32,
            strtab.len() as u32,
            0,
            0,
            1,
            0,
        ]);
        body.extend_from_slice(&strtab);
        let shstrndx = headers.len() as u16;
        let nm = name(&mut shstr, ".shstrtab");
        // Its length includes its own name, added just above.
        headers.push([
            nm,
            3,
            0,
            0,
            body.len() as u32,
            shstr.len() as u32,
            0,
            0,
            1,
            0,
        ]);
        body.extend_from_slice(&shstr);
        let shoff = body.len() as u32;
        for h in &headers {
            for w in h {
                body.extend_from_slice(&w.to_le_bytes());
            }
        }
        body[..4].copy_from_slice(b"\x7fELF");
        body[4] = 1; // 32-bit
        body[5] = 1; // little endian
        body[0x20..0x24].copy_from_slice(&shoff.to_le_bytes());
        body[0x2E..0x30].copy_from_slice(&40u16.to_le_bytes());
        body[0x30..0x32].copy_from_slice(&(headers.len() as u16).to_le_bytes());
        body[0x32..0x34].copy_from_slice(&shstrndx.to_le_bytes());
        body
    }

    const PROGBITS: u32 = 1;
    const NOBITS: u32 = 8;
    const ALLOC: u32 = 2;

    fn cortex_m_image(text: u32, bss: u32, symbols: &[&str]) -> Vec<u8> {
        image(
            &[
                (".vector_table", PROGBITS, ALLOC, 0x0800_0000, 392),
                (".text", PROGBITS, ALLOC | 4, 0x0800_0188, text),
                (".data", PROGBITS, ALLOC | 1, 0x2000_0000, 72),
                (".bss", NOBITS, ALLOC | 1, 0x2000_0048, bss),
                (".defmt", PROGBITS, 0, 0, 25),
                (".debug_info", PROGBITS, 0, 0, 300),
            ],
            symbols,
        )
    }

    #[test]
    fn reads_sections_and_adds_flash_and_ram_like_berkeley_size() {
        let bytes = cortex_m_image(1000, 920, &["main", "TIM7"]);
        let sections = elf::sections(&bytes).unwrap();
        let names: Vec<_> = sections.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "",
                ".vector_table",
                ".text",
                ".data",
                ".bss",
                ".defmt",
                ".debug_info",
                ".symtab",
                ".strtab",
                ".shstrtab"
            ]
        );
        assert_eq!(elf::symbols(&bytes).unwrap(), ["", "main", "TIM7"]);
        let usage = Usage::of(&sections, vec![]);
        // text + data: 392 + 1000 + 72; data + bss: 72 + 920.
        assert_eq!(usage.flash_bytes(), 1464);
        assert_eq!(usage.ram_bytes(), 992);
        assert!(usage.over_budget().is_empty());
        let report = usage.report("image");
        assert!(report.contains("flash   1464 B"), "{report}");
        assert!(report.contains(".bss 920"), "{report}");
    }

    #[test]
    fn over_budget_flash_ram_and_heap_are_each_reported() {
        let big = cortex_m_image(64 * 1024, 16 * 1024, &["__rust_alloc", "main"]);
        let heap = elf::symbols(&big)
            .unwrap()
            .into_iter()
            .filter(|s| HEAP_SYMBOLS.contains(&s.as_str()))
            .collect();
        let usage = Usage::of(&elf::sections(&big).unwrap(), heap);
        let problems = usage.over_budget();
        assert_eq!(problems.len(), 3, "{problems:?}");
        assert!(problems[0].starts_with("flash 66000 B"), "{problems:?}");
        assert!(problems[1].starts_with("RAM 16456 B"), "{problems:?}");
        assert!(problems[2].contains("__rust_alloc"), "{problems:?}");
        // Exactly at the budget is within it.
        let edge = cortex_m_image(65_536 - 392 - 72, 16 * 1024 - 72, &[]);
        let usage = Usage::of(&elf::sections(&edge).unwrap(), vec![]);
        assert_eq!(usage.flash_bytes(), FLASH_BUDGET);
        assert_eq!(usage.ram_bytes(), RAM_BUDGET);
        assert!(usage.over_budget().is_empty());
    }

    #[test]
    fn sections_outside_the_memory_map_are_an_error() {
        let bytes = image(&[(".text", PROGBITS, ALLOC, 0x0000_1000, 10)], &[]);
        let usage = Usage::of(&elf::sections(&bytes).unwrap(), vec![]);
        assert_eq!(usage.over_budget().len(), 1);
    }

    #[test]
    fn rejects_what_is_not_a_cortex_m_elf() {
        assert!(elf::sections(b"not an elf").is_err());
        let mut bytes = cortex_m_image(10, 10, &[]);
        bytes[4] = 2; // 64-bit
        assert!(elf::sections(&bytes).is_err());
        let bytes = cortex_m_image(10, 10, &[]);
        assert!(elf::sections(&bytes[..100]).is_err(), "truncated");
    }

    #[test]
    fn control_rate_argument() {
        let args = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(parse_args(&[]), Ok(None));
        assert_eq!(
            parse_args(&args(&["--control-hz", "10000"])),
            Ok(Some(10_000))
        );
        assert!(parse_args(&args(&["--control-hz", "20000"])).is_err());
        assert!(parse_args(&args(&["--control-hz", "fast"])).is_err());
        assert!(parse_args(&args(&["--release"])).is_err());
    }
}
