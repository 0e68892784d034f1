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

mod decode;

use decode::{decode, Decoded};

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

#[cfg(test)]
mod tests;
