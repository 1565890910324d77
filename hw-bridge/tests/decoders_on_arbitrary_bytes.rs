//! Arbitrary bytes into every decoder never panic, and a counting allocator (this binary's global
//! allocator) shows that no decoder allocates beyond the named limits, however large the sizes
//! the bytes announce.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use hw_bridge::codec::{
    CameraMessage, ControllerCommand, Decode, EStopCommand, EStopState, Encode, HeadRecord,
    LoadSaveString, LockstepReply, LockstepRequest, TEKKOTSU_IMAGE_MAGIC, TextLine, WalkRecord,
    WorldState,
};
use hw_bridge::limits::{
    MAX_CAMERA_MESSAGE_BYTES, MAX_IMAGE_BYTES, MAX_JPEG_BYTES, MAX_LOADSAVE_STRING_BYTES,
    MAX_TEXT_LINE_BYTES, MAX_ZENITH_WIDTH,
};
use hw_bridge::{StreamDecoder, StreamError};
use proptest::prelude::*;

/// Counts, per thread and only while armed, the largest single allocation and the total bytes
/// allocated.
struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static PEAK: Cell<usize> = const { Cell::new(0) };
    static TOTAL: Cell<usize> = const { Cell::new(0) };
}

fn note(size: usize) {
    let _ = ARMED.try_with(|armed| {
        if armed.get() {
            let _ = PEAK.try_with(|p| p.set(p.get().max(size)));
            let _ = TOTAL.try_with(|t| t.set(t.get() + size));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Runs `f` with counting armed; returns (largest single allocation, total allocated).
fn measure(f: impl FnOnce()) -> (usize, usize) {
    PEAK.with(|p| p.set(0));
    TOTAL.with(|t| t.set(0));
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    (PEAK.with(Cell::get), TOTAL.with(Cell::get))
}

/// Error messages and small records: anything under this is not "a buffer a peer announced".
const SMALL: usize = 4096;

/// Decodes `bytes` with `D`, once whole and once through a stream decoder that reads them and
/// then sees the stream end; checks the allocation bounds of both.
fn check<D: Decode>(bytes: &[u8], single_limit: usize, total_limit: usize) {
    let (peak, total) = measure(|| {
        let _ = D::decode(bytes);
    });
    assert!(
        peak <= single_limit && total <= total_limit,
        "{}: decode allocated {peak} at once / {total} in all for {} input bytes",
        D::RECORD,
        bytes.len()
    );
    let (peak, _) = measure(|| {
        let mut dec = StreamDecoder::<D>::new();
        let mut reader = bytes;
        for _ in 0..64 {
            match dec.read_record(&mut reader) {
                Ok(_) => continue,
                Err(StreamError::Decode(e)) if e.resume_at().is_some() => continue,
                Err(_) => break,
            }
        }
    });
    // The stream buffer grows only as far as the decoder's hints allow, plus one read chunk.
    assert!(
        peak <= D::MAX_RECORD_BYTES.max(single_limit) + 64 * 1024 + SMALL,
        "{}: stream decoding allocated {peak} at once",
        D::RECORD
    );
}

fn check_all(bytes: &[u8]) {
    check::<WalkRecord>(bytes, SMALL, SMALL);
    check::<HeadRecord>(bytes, SMALL, SMALL);
    check::<TextLine>(
        bytes,
        MAX_TEXT_LINE_BYTES + SMALL,
        2 * MAX_TEXT_LINE_BYTES + SMALL,
    );
    check::<EStopCommand>(
        bytes,
        MAX_TEXT_LINE_BYTES + SMALL,
        4 * MAX_TEXT_LINE_BYTES + SMALL,
    );
    check::<EStopState>(
        bytes,
        MAX_TEXT_LINE_BYTES + SMALL,
        4 * MAX_TEXT_LINE_BYTES + SMALL,
    );
    check::<ControllerCommand>(
        bytes,
        MAX_TEXT_LINE_BYTES + SMALL,
        4 * MAX_TEXT_LINE_BYTES + SMALL,
    );
    check::<LoadSaveString>(
        bytes,
        MAX_LOADSAVE_STRING_BYTES + SMALL,
        MAX_LOADSAVE_STRING_BYTES + SMALL,
    );
    check::<WorldState>(bytes, SMALL, SMALL);
    check::<CameraMessage>(
        bytes,
        MAX_IMAGE_BYTES.max(MAX_JPEG_BYTES) + SMALL,
        MAX_IMAGE_BYTES + MAX_JPEG_BYTES + MAX_LOADSAVE_STRING_BYTES + SMALL,
    );
    check::<LockstepRequest>(bytes, SMALL, SMALL);
    check::<LockstepReply>(
        bytes,
        MAX_LOADSAVE_STRING_BYTES + SMALL,
        MAX_LOADSAVE_STRING_BYTES + SMALL,
    );
}

/// A camera message that starts right (the image magic) and goes on with arbitrary fields, so
/// the size checks deep in the decoder are reached.
fn camera_like() -> impl Strategy<Value = Vec<u8>> {
    (
        0u32..3,
        0u32..3,
        any::<u32>(),
        any::<u32>(),
        any::<u32>(),
        any::<u32>(),
        prop::sample::select(vec![
            &b"RawImage"[..],
            &b"JPEGColor"[..],
            &b"JPEGGrayscale"[..],
            &b"blank"[..],
            &b"RLEImage"[..],
        ]),
        any::<u32>(),
        prop::collection::vec(any::<u8>(), 0..512),
    )
        .prop_map(|(enc, comp, w, h, bw, bh, fmt, len, tail)| {
            let mut b = TEKKOTSU_IMAGE_MAGIC.to_vec();
            for v in [enc, comp, w % 500, h % 400, 0, 0] {
                b.extend_from_slice(&v.to_le_bytes());
            }
            b.extend_from_slice(b"\x08\x00\x00\x00FbkImage\x00");
            for v in [bw % 500, bh % 400, 4, 0] {
                b.extend_from_slice(&v.to_le_bytes());
            }
            b.extend_from_slice(&(fmt.len() as u32).to_le_bytes());
            b.extend_from_slice(fmt);
            b.push(0);
            b.extend_from_slice(&len.to_le_bytes());
            b.extend_from_slice(&tail);
            b
        })
}

/// A lockstep `ZNTH` reply with arbitrary sizes and a short tail: the size checks come before
/// the pixels are asked for.
fn zenith_like() -> impl Strategy<Value = Vec<u8>> {
    (
        any::<u64>(),
        any::<u32>(),
        any::<u32>(),
        prop::collection::vec(any::<u8>(), 0..512),
    )
        .prop_map(|(steps, w, h, tail)| {
            let mut b = b"ZNTH".to_vec();
            b.extend_from_slice(&steps.to_le_bytes());
            b.extend_from_slice(&w.to_le_bytes());
            b.extend_from_slice(&h.to_le_bytes());
            b.extend_from_slice(&tail);
            b
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn zenith_replies_with_arbitrary_sizes_never_overallocate(bytes in zenith_like()) {
        let (peak, _) = measure(|| {
            let _ = LockstepReply::decode(&bytes);
        });
        prop_assert!(peak <= SMALL, "allocated {peak} for a ZNTH header");
        check_all(&bytes);
    }

    #[test]
    fn arbitrary_bytes_never_panic_or_overallocate(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        check_all(&bytes);
    }

    #[test]
    fn camera_headers_with_arbitrary_sizes_never_overallocate(bytes in camera_like()) {
        check_all(&bytes);
    }

    #[test]
    fn world_states_with_arbitrary_counts_never_panic(
        counts in prop::collection::vec(any::<u32>(), 4),
        fill in any::<u8>(),
    ) {
        let mut b = WorldState::default().to_bytes().unwrap();
        for (at, c) in [14usize, 206, 254, 298].into_iter().zip(counts) {
            b[at..at + 4].copy_from_slice(&c.to_le_bytes());
        }
        b.extend(std::iter::repeat_n(fill, 64));
        check_all(&b);
    }
}

#[test]
fn huge_announced_sizes_cost_an_error_not_an_allocation() {
    let mut cases: Vec<Vec<u8>> = Vec::new();
    // A LoadSave string of 4 GiB.
    cases.push(vec![0xFF, 0xFF, 0xFF, 0xFF, b'x']);
    // An image of 65535×65535.
    let mut b = TEKKOTSU_IMAGE_MAGIC.to_vec();
    for v in [1u32, 0, 65_535, 65_535, 0, 0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    cases.push(b);
    // A JPEG of 2 GiB inside a plausible 104×80 frame.
    let mut b = TEKKOTSU_IMAGE_MAGIC.to_vec();
    for v in [0u32, 1, 104, 80, 0, 0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(b"\x08\x00\x00\x00FbkImage\x00");
    for v in [104u32, 80, 3, 0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(b"\x09\x00\x00\x00JPEGColor\x00");
    b.extend_from_slice(&0x8000_0000u32.to_le_bytes());
    cases.push(b);
    // A colour image one column wider than the largest layer: 417×320×3 bytes.
    let mut b = TEKKOTSU_IMAGE_MAGIC.to_vec();
    for v in [0u32, 0, 417, 320, 0, 0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    cases.push(b);

    for bytes in &cases {
        let (peak, _) = measure(|| {
            let result = CameraMessage::decode(bytes);
            assert!(result.is_err(), "{result:?}");
        });
        assert!(peak < SMALL, "allocated {peak} for an announced size");
        let (peak, _) = measure(|| {
            let _ = LoadSaveString::decode(bytes);
        });
        assert!(peak < SMALL);
    }
    const { assert!(MAX_CAMERA_MESSAGE_BYTES >= MAX_IMAGE_BYTES + MAX_JPEG_BYTES) };

    // A zenith frame of 65535×65535 and one a pixel wider than MAX_ZENITH_WIDTH.
    for (w, h) in [(65_535u32, 65_535u32), (MAX_ZENITH_WIDTH + 1, 1)] {
        let mut b = b"ZNTH".to_vec();
        b.extend_from_slice(&0u64.to_le_bytes());
        b.extend_from_slice(&w.to_le_bytes());
        b.extend_from_slice(&h.to_le_bytes());
        let (peak, _) = measure(|| {
            let result = LockstepReply::decode(&b);
            assert!(
                matches!(result, Err(hw_bridge::DecodeError::TooLarge { .. })),
                "{result:?}"
            );
        });
        assert!(
            peak < SMALL,
            "allocated {peak} for an announced zenith size"
        );
    }
}

#[test]
fn the_counting_allocator_sees_a_large_allocation() {
    let (peak, total) = measure(|| {
        let v = vec![0u8; 1 << 20];
        std::hint::black_box(&v);
    });
    assert!(peak >= 1 << 20 && total >= 1 << 20);
}
