//! The Thumb-2 decoder of [`super`]: one walk over a function's code for
//! the stack-pointer decrements (its frame) and the branches that may leave
//! it (its calls), skipping the data that the `$d` mapping symbols mark.

use super::Frame;

/// A branch to a known offset of the same section (or, relocated, elsewhere).
pub(super) struct Branch {
    pub(super) at: u64,
    pub(super) target: u64,
}

pub(super) struct Decoded {
    pub(super) frame: Frame,
    pub(super) branches: Vec<Branch>,
    pub(super) indirect: bool,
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
pub(super) fn thumb_expand_immediate(imm12: u32) -> u32 {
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
pub(super) fn decode(bytes: &[u8], start: u64, end: u64, regions: &[(u64, bool)]) -> Decoded {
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
