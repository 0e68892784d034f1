//! The decoder and the call graph on hand-assembled code.

use super::decode::thumb_expand_immediate;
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
