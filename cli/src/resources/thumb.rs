//! What a Thumb-2 static library costs, read from its object files: the
//! `.text` and read-only data the linker keeps for a set of entry points,
//! the frame of every function and the deepest stack below each entry.
//!
//! The library is the one `cdpr report` builds for `thumbv7em-none-eabihf`
//! (a `staticlib`, so `core`, `libm` and `compiler_builtins` are in it too).
//! Rust puts every function in its own section, and the linker keeps exactly
//! the sections reachable by relocations from what the firmware calls
//! (`--gc-sections`), so the kept size is the sum over sections reached from
//! the entries, following every relocation.
//!
//! The stack bound is the longest path of the call graph, each function
//! weighted by its frame:
//!
//! ```text
//! stack(f) = frame(f) + max_{g called by f} stack(g)
//! ```
//!
//! where `frame(f)` is the sum of every stack-pointer decrement in `f`'s code
//! (`push`, `vpush`, `sub sp`), so a function that allocates in two places
//! counts both: a bound, never an underestimate. A tail call (`b.w` to another
//! function) counts as a call, again an upper bound. A call edge is a `bl`,
//! `b.w` or `b<cond>.w` whose target is another function, found from its
//! relocation or, inside one section, from its encoded offset. An indirect
//! call (`blx rN`, `bx rN` other than `bx lr`), recursion, an unresolved
//! callee or a frame the decoder cannot size makes the bound unknown, and the
//! report says which function is to blame rather than guessing.
//!
//! Data inside code (literal pools, `tbb` tables) is skipped by the ELF
//! mapping symbols `$t`/`$d` that mark code and data.

use object::read::archive::ArchiveFile;
use object::{
    Object, ObjectSection, ObjectSymbol, RelocationTarget, SectionIndex, SectionKind, SymbolKind,
    SymbolSection,
};
use std::collections::{BTreeMap, HashMap};

/// A section of one member of the archive.
type SectionKey = (usize, usize);

/// What a section holds, for the size split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holds {
    Code,
    ReadOnlyData,
    Data,
    Other,
}

struct Section {
    crate_name: String,
    holds: Holds,
    size: u64,
    /// The sections its relocations point into.
    refers_to: Vec<SectionKey>,
}

/// A function's own stack use.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Frame {
    /// Bytes below the stack pointer at entry.
    Bytes(u64),
    /// The decoder could not size it (e.g. `sub sp, sp, rN` of a non-constant).
    Unknown(String),
}

/// One call out of a function.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Callee {
    Function(usize),
    /// A symbol no member of the archive defines.
    Unresolved(String),
    /// Offset `.2` of section `.1` of member `.0`: only while the archive is
    /// read, until every function is known ([`Library::read`] resolves it).
    Located(usize, usize, u64),
    /// Through a register: the callee is not known statically.
    Indirect,
}

/// A function of the archive.
pub struct Function {
    /// Demangled, without the hash.
    pub name: String,
    pub frame: Frame,
    pub calls: Vec<Callee>,
    section: SectionKey,
}

/// The parsed archive.
pub struct Library {
    pub functions: Vec<Function>,
    sections: BTreeMap<SectionKey, Section>,
    by_symbol: HashMap<String, usize>,
    statics: HashMap<String, Vec<u8>>,
}

/// The deepest stack below an entry.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StackBound {
    pub bytes: u64,
    /// The deepest path, entry first, each with its own frame.
    pub path: Vec<(String, u64)>,
}

/// What the linker keeps for a set of entries.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Footprint {
    pub text: u64,
    pub read_only: u64,
    /// `.text` by crate (the generated module, core, libm, compiler_builtins).
    pub text_by_crate: BTreeMap<String, u64>,
    /// Reachable functions whose name says they panic (none, for panic-free code).
    pub panicking: Vec<String>,
}

const R_ARM_THM_CALL: u32 = 10;
const R_ARM_THM_JUMP24: u32 = 30;
const R_ARM_THM_JUMP19: u32 = 51;

impl Library {
    /// Parse a `staticlib` built for a Thumb-2 target.
    pub fn read(archive_bytes: &[u8]) -> Result<Self, String> {
        let members = object_members(archive_bytes)?;
        let mut library = Library {
            functions: Vec::new(),
            sections: BTreeMap::new(),
            by_symbol: HashMap::new(),
            statics: HashMap::new(),
        };
        // Global definitions first: relocations of one member resolve into another.
        let globals = global_definitions(&members);
        let mut located: HashMap<SectionKey, Vec<(u64, usize)>> = HashMap::new();
        for (m, (crate_name, file)) in members.iter().enumerate() {
            let member = Member {
                index: m,
                file,
                globals: &globals,
            };
            library.read_sections(&member, crate_name);
            let (starts, mut mapping) = library.read_symbols(file);
            for (s, list) in starts {
                let regions = mapping.remove(&s).unwrap_or_default();
                library.read_functions(&member, s, list, regions, &mut located);
            }
        }
        library.resolve_located(located);
        Ok(library)
    }

    /// Every section of a member: what it holds, its size, where its
    /// relocations point.
    fn read_sections(&mut self, member: &Member, crate_name: &str) {
        for section in member.file.sections() {
            let holds = match section.kind() {
                SectionKind::Text => Holds::Code,
                SectionKind::ReadOnlyData
                | SectionKind::ReadOnlyString
                | SectionKind::ReadOnlyDataWithRel => Holds::ReadOnlyData,
                SectionKind::Data | SectionKind::UninitializedData => Holds::Data,
                _ => Holds::Other,
            };
            let mut refers_to = Vec::new();
            for (_, relocation) in section.relocations() {
                if let Some((tm, ts, _, None)) = member.resolve(relocation.target()) {
                    refers_to.push((tm, ts));
                }
            }
            self.sections.insert(
                (member.index, section.index().0),
                Section {
                    crate_name: crate_name.to_string(),
                    holds,
                    size: section.size(),
                    refers_to,
                },
            );
        }
    }

    /// A member's functions (defined text symbols: start, size, name) and
    /// code/data mapping symbols, by section; its global data symbols are
    /// kept as statics on the way.
    fn read_symbols(&mut self, file: &object::File) -> (FunctionStarts, Mappings) {
        let mut starts: FunctionStarts = BTreeMap::new();
        let mut mapping: Mappings = BTreeMap::new();
        for symbol in file.symbols() {
            let (SymbolSection::Section(s), Ok(name)) = (symbol.section(), symbol.name()) else {
                continue;
            };
            if name.starts_with("$t") || name.starts_with("$d") {
                mapping
                    .entry(s.0)
                    .or_default()
                    .push((symbol.address(), name.starts_with("$t")));
            } else if symbol.kind() == SymbolKind::Text {
                starts.entry(s.0).or_default().push((
                    symbol.address() & !1,
                    symbol.size(),
                    name.to_string(),
                ));
            } else if symbol.kind() == SymbolKind::Data && symbol.is_global() {
                if let Ok(section) = file.section_by_index(SectionIndex(s.0)) {
                    if let Ok(bytes) = section.data() {
                        let at = symbol.address() as usize;
                        let end = (at + symbol.size() as usize).min(bytes.len());
                        if at <= end {
                            self.statics
                                .insert(name.to_string(), bytes[at..end].to_vec());
                        }
                    }
                }
            }
        }
        (starts, mapping)
    }

    /// The functions of section `s`, sized by their symbol or, for assembly
    /// without `.size`, up to the next function; each decoded for its frame
    /// and calls.
    fn read_functions(
        &mut self,
        member: &Member,
        s: usize,
        mut list: Vec<(u64, u64, String)>,
        mut regions: Vec<(u64, bool)>,
        located: &mut HashMap<SectionKey, Vec<(u64, usize)>>,
    ) {
        list.sort();
        list.dedup_by(|b, a| a.0 == b.0);
        let Ok(section) = member.file.section_by_index(SectionIndex(s)) else {
            return;
        };
        let bytes = section.data().unwrap_or(&[]);
        regions.sort();
        let relocated: HashMap<u64, Target> = section
            .relocations()
            .filter(|(_, r)| {
                matches!(
                    r.flags(),
                    object::RelocationFlags::Elf { r_type }
                        if r_type == R_ARM_THM_CALL
                            || r_type == R_ARM_THM_JUMP24
                            || r_type == R_ARM_THM_JUMP19
                )
            })
            .filter_map(|(at, r)| member.resolve(r.target()).map(|t| (at, t)))
            .collect();
        for (k, (start, size, name)) in list.iter().enumerate() {
            let end = match (*size, list.get(k + 1)) {
                (0, Some(next)) => next.0,
                (0, None) => bytes.len() as u64,
                (size, _) => start + size,
            }
            .min(bytes.len() as u64);
            let decoded = decode(bytes, *start, end, &regions);
            let calls = calls_of(&decoded, &relocated, (member.index, s), *start..end);
            let index = self.functions.len();
            located
                .entry((member.index, s))
                .or_default()
                .push((*start, index));
            self.by_symbol.insert(name.clone(), index);
            self.functions.push(Function {
                name: format!("{:#}", rustc_demangle::demangle(name)),
                frame: decoded.frame,
                calls,
                section: (member.index, s),
            });
        }
    }

    /// The located call targets (a callee may come later in the archive)
    /// resolved to functions.
    fn resolve_located(&mut self, mut located: HashMap<SectionKey, Vec<(u64, usize)>>) {
        for list in located.values_mut() {
            list.sort();
        }
        let find = |m: usize, s: usize, at: u64| -> Option<usize> {
            let list = located.get(&(m, s))?;
            let k = list.partition_point(|&(start, _)| start <= at);
            list.get(k.checked_sub(1)?).map(|&(_, f)| f)
        };
        for function in &mut self.functions {
            for call in &mut function.calls {
                if let Callee::Located(m, s, at) = *call {
                    *call = match find(m, s, at) {
                        Some(f) => Callee::Function(f),
                        None => Callee::Unresolved(format!(
                            "a branch into section {s} of member {m} at {at:#x}"
                        )),
                    };
                }
            }
            function.calls.sort_by_key(|c| format!("{c:?}"));
            function.calls.dedup();
        }
    }

    /// The function whose (mangled) symbol is `symbol`.
    pub fn function(&self, symbol: &str) -> Option<usize> {
        self.by_symbol.get(symbol).copied()
    }

    /// The bytes of the global data symbol `symbol`.
    pub fn static_bytes(&self, symbol: &str) -> Option<&[u8]> {
        self.statics.get(symbol).map(|b| b.as_slice())
    }

    /// The deepest stack below `entry`, or why it cannot be bounded.
    pub fn worst_stack(&self, entry: usize) -> Result<StackBound, String> {
        let mut memo: HashMap<usize, Result<(u64, Option<usize>), String>> = HashMap::new();
        let mut on_path = Vec::new();
        self.deepest(entry, &mut memo, &mut on_path)?;
        let mut path = Vec::new();
        let mut at = Some(entry);
        let lost = || "the stack bound lost its path".to_string();
        while let Some(f) = at {
            let (_, next) = memo.get(&f).cloned().ok_or_else(lost)??;
            let (Some(function), Some(Frame::Bytes(frame))) = (
                self.functions.get(f),
                self.functions.get(f).map(|g| &g.frame),
            ) else {
                return Err(lost());
            };
            path.push((function.name.clone(), *frame));
            at = next;
        }
        let bytes = memo.get(&entry).cloned().ok_or_else(lost)??.0;
        Ok(StackBound { bytes, path })
    }

    fn deepest(
        &self,
        f: usize,
        memo: &mut HashMap<usize, Result<(u64, Option<usize>), String>>,
        on_path: &mut Vec<usize>,
    ) -> Result<u64, String> {
        if let Some(known) = memo.get(&f) {
            return known.clone().map(|(bytes, _)| bytes);
        }
        let function = &self.functions[f];
        if on_path.contains(&f) {
            return Err(format!("recursion through `{}`", function.name));
        }
        let result = (|| {
            let frame = match &function.frame {
                Frame::Bytes(b) => *b,
                Frame::Unknown(why) => return Err(format!("`{}`: {why}", function.name)),
            };
            on_path.push(f);
            let mut worst = (0, None);
            for call in &function.calls {
                match call {
                    Callee::Function(g) => {
                        let below = self.deepest(*g, memo, on_path)?;
                        if below > worst.0 || worst.1.is_none() {
                            worst = (below.max(worst.0), Some(*g));
                        }
                    }
                    Callee::Unresolved(name) => {
                        return Err(format!(
                            "`{}` calls `{name}`, which the library does not define",
                            function.name
                        ))
                    }
                    Callee::Located(..) => {
                        return Err(format!(
                            "`{}` calls a branch target left unresolved",
                            function.name
                        ))
                    }
                    Callee::Indirect => {
                        return Err(format!("`{}` calls through a register", function.name))
                    }
                }
            }
            on_path.pop();
            Ok((frame + worst.0, worst.1))
        })();
        if result.is_err() {
            on_path.retain(|&g| g != f);
        }
        memo.insert(f, result.clone());
        result.map(|(bytes, _)| bytes)
    }

    /// What the linker keeps when the firmware calls `entries`.
    pub fn footprint(&self, entries: &[usize]) -> Footprint {
        let mut seen: Vec<SectionKey> =
            entries.iter().map(|&f| self.functions[f].section).collect();
        let mut k = 0;
        while k < seen.len() {
            if let Some(section) = self.sections.get(&seen[k]) {
                for target in &section.refers_to {
                    if !seen.contains(target) {
                        seen.push(*target);
                    }
                }
            }
            k += 1;
        }
        let mut footprint = Footprint::default();
        for key in &seen {
            let Some(section) = self.sections.get(key) else {
                continue;
            };
            match section.holds {
                Holds::Code => {
                    footprint.text += section.size;
                    *footprint
                        .text_by_crate
                        .entry(section.crate_name.clone())
                        .or_default() += section.size;
                }
                Holds::ReadOnlyData => footprint.read_only += section.size,
                Holds::Data | Holds::Other => {}
            }
        }
        footprint.panicking = self
            .functions
            .iter()
            .filter(|f| seen.contains(&f.section) && f.name.contains("panic"))
            .map(|f| f.name.clone())
            .collect();
        footprint.panicking.sort();
        footprint.panicking.dedup();
        footprint
    }
}

/// Where a relocation points: member, section, offset, or the name of a
/// symbol no member defines (member `usize::MAX`).
type Target = (usize, usize, u64, Option<String>);
/// Defined text symbols by section: start, size, name.
type FunctionStarts = BTreeMap<usize, Vec<(u64, u64, String)>>;
/// `$t`/`$d` mapping symbols by section: address, whether code starts there.
type Mappings = BTreeMap<usize, Vec<(u64, bool)>>;

/// The object files of a `staticlib`, each with its crate's name.
fn object_members(archive_bytes: &[u8]) -> Result<Vec<(String, object::File<'_>)>, String> {
    let archive = ArchiveFile::parse(archive_bytes).map_err(|e| e.to_string())?;
    let mut members = Vec::new();
    for member in archive.members() {
        let member = member.map_err(|e| e.to_string())?;
        let name = String::from_utf8_lossy(member.name()).into_owned();
        if !name.ends_with(".o") {
            continue;
        }
        let data = member.data(archive_bytes).map_err(|e| e.to_string())?;
        let file = object::File::parse(data).map_err(|e| format!("{name}: {e}"))?;
        let crate_name = name.split(['-', '.']).next().unwrap_or("").to_string();
        members.push((crate_name, file));
    }
    Ok(members)
}

/// Every global symbol a member defines: its member, section and address.
fn global_definitions(members: &[(String, object::File)]) -> HashMap<String, (usize, usize, u64)> {
    let mut globals = HashMap::new();
    for (m, (_, file)) in members.iter().enumerate() {
        for symbol in file.symbols() {
            if let (true, SymbolSection::Section(s), Ok(name)) =
                (symbol.is_global(), symbol.section(), symbol.name())
            {
                if symbol.is_definition() {
                    globals.insert(name.to_string(), (m, s.0, symbol.address() & !1));
                }
            }
        }
    }
    globals
}

/// One member of the archive as its relocations are resolved.
struct Member<'a, 'data> {
    index: usize,
    file: &'a object::File<'data>,
    globals: &'a HashMap<String, (usize, usize, u64)>,
}

impl Member<'_, '_> {
    /// Where `target` points: into a section of this member, into the
    /// member that defines the symbol, or to a symbol none defines.
    fn resolve(&self, target: RelocationTarget) -> Option<Target> {
        let m = self.index;
        match target {
            RelocationTarget::Symbol(i) => {
                let symbol = self.file.symbol_by_index(i).ok()?;
                match symbol.section() {
                    SymbolSection::Section(s) => {
                        let at = if symbol.kind() == SymbolKind::Section {
                            0
                        } else {
                            symbol.address() & !1
                        };
                        Some((m, s.0, at, None))
                    }
                    _ => {
                        let name = symbol.name().ok()?.to_string();
                        match self.globals.get(&name) {
                            Some(&(gm, gs, at)) => Some((gm, gs, at, None)),
                            None => Some((usize::MAX, 0, 0, Some(name))),
                        }
                    }
                }
            }
            RelocationTarget::Section(s) => Some((m, s.0, 0, None)),
            _ => None,
        }
    }
}

/// The calls out of one function at `range` of section `section`: every
/// call relocation inside it (whether or not the decoder's walk met its
/// instruction), every branch resolved at assembly time that leaves it, and
/// an indirect call if it has one.
fn calls_of(
    decoded: &Decoded,
    relocated: &HashMap<u64, Target>,
    (m, s): SectionKey,
    range: std::ops::Range<u64>,
) -> Vec<Callee> {
    let mut calls = Vec::new();
    let decoded_at: HashMap<u64, u64> = decoded.branches.iter().map(|b| (b.at, b.target)).collect();
    for (&at, (tm, ts, symbol_at, unresolved)) in
        relocated.iter().filter(|(&at, _)| range.contains(&at))
    {
        match unresolved {
            Some(name) => calls.push(Callee::Unresolved(name.clone())),
            None => {
                // REL: the instruction holds the addend A (−4 to call
                // the symbol itself) and the target is S + A + 4.
                let a_plus_4 = decoded_at.get(&at).map_or(0, |t| t.wrapping_sub(at));
                calls.push(located_call(*tm, *ts, symbol_at.wrapping_add(a_plus_4)));
            }
        }
    }
    for branch in &decoded.branches {
        if !relocated.contains_key(&branch.at) && !range.contains(&branch.target) {
            calls.push(located_call(m, s, branch.target));
        }
    }
    if decoded.indirect {
        calls.push(Callee::Indirect);
    }
    calls
}

/// A call to `offset` of section `section` of member `member`, resolved to
/// its function once every function is known (see the end of [`Library::read`]).
fn located_call(member: usize, section: usize, offset: u64) -> Callee {
    Callee::Located(member, section, offset)
}

/// A branch to a known offset of the same section (or, relocated, elsewhere).
struct Branch {
    at: u64,
    target: u64,
}

struct Decoded {
    frame: Frame,
    branches: Vec<Branch>,
    indirect: bool,
}

fn halfword(bytes: &[u8], at: u64) -> Option<u16> {
    let at = at as usize;
    Some(u16::from_le_bytes([*bytes.get(at)?, *bytes.get(at + 1)?]))
}

/// How far `mov sp, r{register}` can lower sp: up to 2^k − 4 bytes right
/// after `bfc r{register}, #0, #k`, nothing otherwise (the epilogue
/// restoring a saved stack pointer).
fn realignment(
    aligned: &[Option<(u64, usize)>; 16],
    register: u16,
    recent: &impl Fn(usize) -> bool,
) -> u64 {
    match aligned[usize::from(register & 0xf)] {
        Some((alignment, set)) if recent(set) => alignment.saturating_sub(4),
        _ => 0,
    }
}

/// ThumbExpandImm of the ARM ARM (A5.3.2): the 12-bit modified immediate.
fn thumb_expand_immediate(imm12: u32) -> u32 {
    if imm12 >> 10 == 0 {
        let byte = imm12 & 0xff;
        match (imm12 >> 8) & 3 {
            0 => byte,
            1 => byte << 16 | byte,
            2 => byte << 24 | byte << 8,
            _ => byte << 24 | byte << 16 | byte << 8 | byte,
        }
    } else {
        let unrotated = 0x80 | (imm12 & 0x7f);
        unrotated.rotate_right(imm12 >> 7)
    }
}

/// The frame and the branches of the code in `[start, end)` of `bytes`.
fn decode(bytes: &[u8], start: u64, end: u64, regions: &[(u64, bool)]) -> Decoded {
    let mut walk = Walk {
        frame: Some(0),
        unknown: None,
        branches: Vec::new(),
        indirect: false,
        constants: [None; 16],
        aligned: [None; 16],
        index: 0,
    };
    let is_code = |at: u64| {
        let k = regions.partition_point(|&(o, _)| o <= at);
        k == 0 || regions[k - 1].1
    };
    let mut at = start;
    while at + 2 <= end {
        if !is_code(at) {
            // Skip to the next code mapping symbol (or the end).
            at = regions
                .iter()
                .find(|&&(o, code)| o > at && code)
                .map_or(end, |&(o, _)| o);
            continue;
        }
        let Some(h1) = halfword(bytes, at) else { break };
        walk.index += 1;
        if h1 >> 11 < 0b11101 {
            walk.narrow(h1);
            at += 2;
            continue;
        }
        let Some(h2) = halfword(bytes, at + 2) else {
            break;
        };
        walk.wide(h1, h2, at);
        at += 4;
    }
    Decoded {
        frame: match (walk.frame, walk.unknown) {
            (Some(bytes), _) => Frame::Bytes(bytes),
            (None, why) => Frame::Unknown(why.unwrap_or_default()),
        },
        branches: walk.branches,
        indirect: walk.indirect,
    }
}

/// The decoder's state along one function.
struct Walk {
    /// The stack-pointer decrements so far (None: one could not be sized).
    frame: Option<u64>,
    /// Why the frame is unknown (the first reason).
    unknown: Option<String>,
    branches: Vec<Branch>,
    indirect: bool,
    /// A register's constant from movw/movt/mov.w, with the index of the
    /// instruction that set it: only trusted two instructions on (the
    /// `movw; movt; sub sp, sp, rN` of a large frame), since the decoder does
    /// not follow every other write to a register.
    constants: [Option<(u32, usize)>; 16],
    /// A register just cleared to an alignment by `bfc rN, #0, #k`: 2^k.
    aligned: [Option<(u64, usize)>; 16],
    /// The instruction's index in the walk.
    index: usize,
}

impl Walk {
    fn add(&mut self, bytes: u64) {
        if let Some(f) = self.frame.as_mut() {
            *f += bytes;
        }
    }

    fn unknown(&mut self, why: String) {
        self.frame = None;
        self.unknown.get_or_insert(why);
    }

    /// Whether a register set at instruction `set` is still trusted.
    fn recent(&self, set: usize) -> bool {
        self.index <= set + 2
    }

    fn realignment(&self, register: u16) -> u64 {
        realignment(&self.aligned, register, &|set| self.recent(set))
    }

    /// A 16-bit instruction.
    fn narrow(&mut self, h1: u16) {
        if h1 & 0xfe00 == 0xb400 {
            // push {list[, lr]}
            self.add(4 * u64::from((h1 & 0xff).count_ones() + u32::from((h1 >> 8) & 1)));
        } else if h1 & 0xff80 == 0xb080 {
            // sub sp, #imm7*4
            self.add(4 * u64::from(h1 & 0x7f));
        } else if h1 & 0xff87 == 0x4685 {
            // mov sp, rm: a realignment lowers sp by up to 2^k − 4 bytes;
            // any other is the epilogue restoring a saved stack pointer.
            self.add(self.realignment((h1 >> 3) & 0xf));
        } else if h1 & 0xff87 == 0x4485 {
            // add sp, rm: by a value the decoder does not follow.
            self.unknown("`add sp, rN`".to_string());
        } else if h1 & 0xff87 == 0x4780 {
            // blx rm
            self.indirect = true;
        } else if h1 & 0xff87 == 0x4700 && (h1 >> 3) & 0xf != 14 {
            // bx rm, other than a return
            self.indirect = true;
        }
    }

    /// A 32-bit instruction at `at`.
    fn wide(&mut self, h1: u16, h2: u16, at: u64) {
        let imm12 = (u32::from((h1 >> 10) & 1) << 11)
            | (u32::from((h2 >> 12) & 7) << 8)
            | u32::from(h2 & 0xff);
        let rd = usize::from((h2 >> 8) & 0xf);
        if h1 == 0xe92d {
            // push.w {list}
            self.add(4 * u64::from((h2 & 0x5fff).count_ones()));
        } else if h1 == 0xf84d && h2 & 0x0f00 == 0x0d00 {
            // str rt, [sp, #-imm8]!
            self.add(u64::from(h2 & 0xff));
        } else if h1 == 0xea4f && h2 & 0x7ff0 == 0x0d00 {
            // mov.w sp, rm: as the 16-bit form.
            self.add(self.realignment(h2 & 0xf));
        } else if h1 == 0xe96d {
            // strd rt, rt2, [sp, #-imm8*4]!
            self.add(4 * u64::from(h2 & 0xff));
        } else if h1 == 0xf36f && h2 & 0x8000 == 0 {
            // bfc rd, #lsb, #width: an alignment when lsb = 0.
            let lsb = ((h2 >> 12) & 7) << 2 | ((h2 >> 6) & 3);
            let msb = h2 & 0x1f;
            if lsb == 0 && msb < 15 {
                self.aligned[rd] = Some((1u64 << (msb + 1), self.index));
            }
        } else if h1 & 0xffbf == 0xed2d && h2 & 0x0e00 == 0x0a00 {
            // vpush {list}
            self.add(4 * u64::from(h2 & 0xff));
        } else if h1 & 0xfbef == 0xf1ad && h2 & 0x8f00 == 0x0d00 {
            // sub.w sp, sp, #const
            self.add(u64::from(thumb_expand_immediate(imm12)));
        } else if h1 & 0xfbff == 0xf2ad && h2 & 0x8f00 == 0x0d00 {
            // subw sp, sp, #imm12
            self.add(u64::from(imm12));
        } else if h1 & 0xffef == 0xebad && h2 & 0x8f00 == 0x0d00 {
            // sub.w sp, sp, rm
            match self.constants[usize::from(h2 & 0xf)] {
                // Unshifted only: a shifted register is not followed.
                Some((c, set)) if self.recent(set) && h2 & 0x70f0 == 0 => self.add(u64::from(c)),
                _ => self.unknown(format!(
                    "`sub sp, sp, r{}` by a value the decoder does not know",
                    h2 & 0xf
                )),
            }
        } else if h1 & 0xfbf0 == 0xf240 && h2 & 0x8000 == 0 {
            // movw rd, #imm16
            self.constants[rd] = Some(((u32::from(h1 & 0xf) << 12) | imm12, self.index));
        } else if h1 & 0xfbf0 == 0xf2c0 && h2 & 0x8000 == 0 {
            // movt rd, #imm16
            let high = (u32::from(h1 & 0xf) << 12) | imm12;
            self.constants[rd] =
                self.constants[rd].map(|(low, _)| ((low & 0xffff) | (high << 16), self.index));
        } else if h1 & 0xfbef == 0xf04f && h2 & 0x8000 == 0 {
            // mov.w rd, #const
            self.constants[rd] = Some((thumb_expand_immediate(imm12), self.index));
        } else if h1 & 0xf800 == 0xf000 && h2 & 0x8000 == 0x8000 {
            self.branch(h1, h2, at);
        }
    }

    /// `bl`, `b.w` or `b<cond>.w` at `at`: its target.
    fn branch(&mut self, h1: u16, h2: u16, at: u64) {
        let s = u32::from((h1 >> 10) & 1);
        let j1 = u32::from((h2 >> 13) & 1);
        let j2 = u32::from((h2 >> 11) & 1);
        match h2 & 0xd000 {
            // bl, b.w: S:I1:I2:imm10:imm11:0, I = !(J ^ S)
            0xd000 | 0x9000 => {
                let i1 = !(j1 ^ s) & 1;
                let i2 = !(j2 ^ s) & 1;
                let raw = (s << 24)
                    | (i1 << 23)
                    | (i2 << 22)
                    | (u32::from(h1 & 0x3ff) << 12)
                    | (u32::from(h2 & 0x7ff) << 1);
                let offset = ((raw << 7) as i32 >> 7) as i64;
                self.branches.push(Branch {
                    at,
                    target: (at as i64 + 4 + offset) as u64,
                });
            }
            // b<cond>.w: S:J2:J1:imm6:imm11:0
            0x8000 if (h1 >> 6) & 0xf < 0xe => {
                let raw = (s << 20)
                    | (j2 << 19)
                    | (j1 << 18)
                    | (u32::from(h1 & 0x3f) << 12)
                    | (u32::from(h2 & 0x7ff) << 1);
                let offset = ((raw << 11) as i32 >> 11) as i64;
                self.branches.push(Branch {
                    at,
                    target: (at as i64 + 4 + offset) as u64,
                });
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn code(halfwords: &[u16]) -> Vec<u8> {
        halfwords.iter().flat_map(|h| h.to_le_bytes()).collect()
    }

    fn frame_of(halfwords: &[u16]) -> Frame {
        let bytes = code(halfwords);
        decode(&bytes, 0, bytes.len() as u64, &[]).frame
    }

    #[test]
    fn prologues_are_sized() {
        // Encodings as `llvm-mc -triple=thumbv7em -show-encoding` gives them.
        // push {r4, r5, r6, r7, lr}; sub sp, #8
        assert_eq!(frame_of(&[0xb5f0, 0xb082]), Frame::Bytes(28));
        // push.w {r4-r11, lr}; vpush {d8-d15}; subw sp, sp, #0x1c8
        assert_eq!(
            frame_of(&[0xe92d, 0x4ff0, 0xed2d, 0x8b10, 0xf2ad, 0x1dc8]),
            Frame::Bytes(36 + 64 + 0x1c8)
        );
        // sub.w sp, sp, #1024 (a modified immediate: 0x80 rotated)
        assert_eq!(frame_of(&[0xf5ad, 0x6d80]), Frame::Bytes(1024));
        assert_eq!(thumb_expand_immediate(0x1ab), 0x00ab_00ab);
        // movw r4, #0x2340; sub.w sp, sp, r4
        assert_eq!(
            frame_of(&[0xf242, 0x3440, 0xebad, 0x0d04]),
            Frame::Bytes(0x2340)
        );
        // sub.w sp, sp, r5 with r5 unknown
        assert!(matches!(frame_of(&[0xebad, 0x0d05]), Frame::Unknown(_)));
        // str lr, [sp, #-4]!
        assert_eq!(frame_of(&[0xf84d, 0xed04]), Frame::Bytes(4));
    }

    #[test]
    fn branches_and_indirect_calls_are_found() {
        // bl to +0x100 from 0: target = 4 + 0x100 (imm11 = 0x80, S=0, J1=J2=1)
        let bytes = code(&[0xf000, 0xf880]);
        let d = decode(&bytes, 0, 4, &[]);
        assert_eq!(d.branches.len(), 1);
        assert_eq!(d.branches[0].target, 0x104);
        // bl backwards by 8 from 0x10: S=1, imm10 = 0x3ff, J1=J2=1, imm11 = 0x7fa
        let mut bytes = vec![0u8; 0x10];
        bytes.extend(code(&[0xf7ff, 0xfffa]));
        let d = decode(&bytes, 0x10, 0x14, &[]);
        assert_eq!(d.branches[0].target, 0x10 + 4 - 12);
        // blx r3 is indirect, bx lr is a return
        assert!(decode(&code(&[0x4798]), 0, 2, &[]).indirect);
        assert!(!decode(&code(&[0x4770]), 0, 2, &[]).indirect);
    }

    #[test]
    fn other_stack_writes_are_sized_or_refused() {
        // str r4, [sp, #-8]!; strd r4, r5, [sp, #-16]!
        assert_eq!(
            frame_of(&[0xf84d, 0x4d08, 0xe96d, 0x4504]),
            Frame::Bytes(8 + 16)
        );
        // bfc r4, #0, #4; mov sp, r4: realigned to 16, up to 12 bytes lower.
        assert_eq!(frame_of(&[0xf36f, 0x0403, 0x46a5]), Frame::Bytes(12));
        assert_eq!(
            frame_of(&[0xf36f, 0x0403, 0xea4f, 0x0d04]),
            Frame::Bytes(12)
        );
        // mov sp, r4 on its own restores a saved stack pointer.
        assert_eq!(frame_of(&[0x46a5]), Frame::Bytes(0));
        // add sp, r4 and a shifted or stale register are not followed.
        assert!(matches!(frame_of(&[0x44a5]), Frame::Unknown(_)));
        assert!(matches!(
            frame_of(&[0xf242, 0x3440, 0xebad, 0x0d84]),
            Frame::Unknown(_)
        ));
        // movw r4, …; movs r4, #1; (two more); sub.w sp, sp, r4: r4 no longer known.
        assert!(matches!(
            frame_of(&[0xf242, 0x3440, 0x2401, 0xbf00, 0xbf00, 0xebad, 0x0d04]),
            Frame::Unknown(_)
        ));
    }

    #[test]
    fn wide_branches_reach_both_ways() {
        // b.w #-256 at 0x200; beq.w #512 at 0x204; bne.w #-64 at 0x208
        let mut bytes = vec![0u8; 0x200];
        bytes.extend(code(&[0xf7ff, 0xbf80, 0xf000, 0x8100, 0xf47f, 0xafe0]));
        let d = decode(&bytes, 0x200, 0x20c, &[]);
        let targets: Vec<u64> = d.branches.iter().map(|b| b.target).collect();
        assert_eq!(targets, vec![0x204 - 256, 0x208 + 512, 0x20c - 64]);
    }

    fn function(name: &str, frame: Frame, calls: Vec<Callee>) -> Function {
        Function {
            name: name.to_string(),
            frame,
            calls,
            section: (0, 0),
        }
    }

    fn library(functions: Vec<Function>) -> Library {
        Library {
            functions,
            sections: BTreeMap::new(),
            by_symbol: HashMap::new(),
            statics: HashMap::new(),
        }
    }

    #[test]
    fn the_deepest_path_is_found_and_what_cannot_be_bounded_is_named() {
        use Callee::Function as F;
        // a(8) → b(16) → d(100); a → c(32) → d: the deepest is a, c, d = 140.
        let l = library(vec![
            function("a", Frame::Bytes(8), vec![F(1), F(2)]),
            function("b", Frame::Bytes(16), vec![F(3)]),
            function("c", Frame::Bytes(32), vec![F(3)]),
            function("d", Frame::Bytes(100), vec![]),
        ]);
        let bound = l.worst_stack(0).unwrap();
        assert_eq!(bound.bytes, 140);
        let names: Vec<&str> = bound.path.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["a", "c", "d"]);
        let recursive = library(vec![
            function("a", Frame::Bytes(8), vec![F(1)]),
            function("b", Frame::Bytes(8), vec![F(0)]),
        ]);
        assert!(recursive.worst_stack(0).unwrap_err().contains("recursion"));
        let indirect = library(vec![function("a", Frame::Bytes(8), vec![Callee::Indirect])]);
        assert!(indirect
            .worst_stack(0)
            .unwrap_err()
            .contains("through a register"));
        let unknown = library(vec![
            function("a", Frame::Bytes(8), vec![F(1)]),
            function("b", Frame::Unknown("`add sp, rN`".into()), vec![]),
        ]);
        assert!(unknown.worst_stack(0).unwrap_err().contains("`b`"));
        let undefined = library(vec![function(
            "a",
            Frame::Bytes(8),
            vec![Callee::Unresolved("memcpy".into())],
        )]);
        assert!(undefined.worst_stack(0).unwrap_err().contains("memcpy"));
    }

    #[test]
    fn data_in_code_is_skipped() {
        // A literal pool that would decode as `push` is not counted.
        let bytes = code(&[0xb580, 0xb5f0, 0xb082]);
        let d = decode(&bytes, 0, 6, &[(0, true), (2, false), (4, true)]);
        assert_eq!(d.frame, Frame::Bytes(8 + 8));
    }
}
