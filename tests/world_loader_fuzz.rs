//! Guards the loader against outside input: mutated world files (bytes deleted, inserted,
//! duplicated; numbers replaced by extreme values) never make it panic, and every world it
//! accepts builds a simulator that steps without panicking.

use aibo_nav::sim::Simulator;
use proptest::prelude::*;

mod common;

#[derive(Debug, Clone)]
enum Mutation {
    Delete { at: usize, len: usize },
    Insert { at: usize, text: String },
    Duplicate { at: usize, len: usize },
    ReplaceNumber { index: usize, with: String },
}

fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("(".to_string()),
        Just(")".to_string()),
        Just(",".to_string()),
        Just(":".to_string()),
        Just("[".to_string()),
        Just("]".to_string()),
        Just("\"".to_string()),
        Just("walls: [],".to_string()),
        Just("x_m: 1.0,".to_string()),
        Just("Flat(2.0)".to_string()),
        Just("//".to_string()),
        Just("/*".to_string()),
        "[a-z_]{1,8}",
        "[0-9.eE+-]{1,6}",
        any::<char>().prop_map(|c| c.to_string()),
    ]
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("0.0".to_string()),
        Just("-1.0".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("1e-308".to_string()),
        Just("4294967296".to_string()),
        Just("-7".to_string()),
        (-100.0f64..100.0).prop_map(|v| format!("{v}")),
        (-3.0f64..3.0).prop_map(|v| format!("{v:.3}")),
        any::<u32>().prop_map(|v| v.to_string()),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1usize..40).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<usize>(), token()).prop_map(|(at, text)| Mutation::Insert { at, text }),
        (any::<usize>(), 1usize..60).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
        (any::<usize>(), number())
            .prop_map(|(index, with)| Mutation::ReplaceNumber { index, with }),
        (any::<usize>(), number())
            .prop_map(|(index, with)| Mutation::ReplaceNumber { index, with }),
    ]
}

/// Byte offsets of character boundaries, so that edits keep the text valid UTF-8.
fn boundary(text: &str, at: usize) -> usize {
    let mut at = at % (text.len() + 1);
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

fn apply(text: &str, m: &Mutation) -> String {
    match m {
        Mutation::Delete { at, len } => {
            let a = boundary(text, *at);
            let b = boundary(text, (a + len).min(text.len()));
            format!("{}{}", &text[..a], &text[b.max(a)..])
        }
        Mutation::Insert { at, text: t } => {
            let a = boundary(text, *at);
            format!("{}{t}{}", &text[..a], &text[a..])
        }
        Mutation::Duplicate { at, len } => {
            let a = boundary(text, *at);
            let b = boundary(text, (a + len).min(text.len())).max(a);
            format!("{}{}{}", &text[..b], &text[a..b], &text[b..])
        }
        Mutation::ReplaceNumber { index, with } => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[index % spans.len()];
            format!("{}{with}{}", &text[..a], &text[b..])
        }
    }
}

/// Byte spans of the numbers in `text` (outside comments or not: it does not matter here).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        let inside_word = i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
        if starts && !inside_word {
            let a = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            spans.push((a, i));
        } else {
            i += 1;
        }
    }
    spans
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn mutated_world_files_never_panic_the_loader(
        which in 0usize..3,
        mutations in prop::collection::vec(mutation(), 1..5),
    ) {
        let name = ["tmaze", "tmaze-mirrored", "empty"][which];
        let mut text = common::world_text(name);
        for m in &mutations {
            text = apply(&text, m);
        }
        if let Ok(world) = common::parse(&text) {
            let mut sim = Simulator::new(&world, 1).expect("a loaded world builds a simulator");
            for _ in 0..2 {
                sim.step_frame();
            }
            let truth = sim.ground_truth();
            prop_assert!(truth.x_m.is_finite() && truth.y_m.is_finite() && truth.yaw_rad.is_finite());
            let o = sim.observation();
            prop_assert!(o.ir.near_mm.is_finite() && o.accel_m_per_s2.iter().all(|a| a.is_finite()));
        }
    }
}

#[test]
fn number_mutations_reach_the_numbers() {
    let text = "a: (x_m: 1.5, y2: -0.25, n: 7)";
    let spans: Vec<&str> = number_spans(text)
        .iter()
        .map(|&(a, b)| &text[a..b])
        .collect();
    assert_eq!(spans, ["1.5", "-0.25", "7"]);
}
