//! The thesis's chapter-4 tables, for `aibo-nav reproduce`'s report: which experiment of
//! [`super::EXPERIMENTS`] answers each, the thesis's figures (or, where it prints none, its
//! verdict quoted from §4.9), the criterion, and a one-line reading of our JSON.
//!
//! A table names its experiment by registry name; a name the registry lacks (an experiment
//! not in this build) is reported as "not available in this build". Experiments of the
//! registry that no table names are reported too, after the tables, with their own markdown.

use serde_json::Value;

/// One table of the thesis's chapter 4.
#[derive(Debug, Clone, Copy)]
pub struct ThesisTable {
    /// Its number ("4.1").
    pub number: &'static str,
    /// What it measures.
    pub title: &'static str,
    /// The registry name of the experiment that answers it.
    pub experiment: &'static str,
    /// The thesis's figures, or its verdict quoted where it prints none (markdown).
    pub thesis: &'static str,
    /// The criterion ours is judged by (used where the experiment's JSON has no `criterion`).
    pub criterion: &'static str,
    /// A one-line reading of the experiment's JSON (`None` where it has not the expected keys).
    pub reading: fn(&Value) -> Option<String>,
}

/// Chapter 4's tables, in order.
pub const THESIS_TABLES: &[ThesisTable] = &[
    ThesisTable {
        number: "4.1",
        title: "Correspondences: exhaustive search against the KD-tree",
        experiment: "correspondences",
        thesis: "exhaustive search 120.006 ms, 62.1 % correspondences; KD-tree (`CvFeatureTree`, \
                 250 leaves, 5 neighbours) 36.535 ms, 59.4 %",
        criterion: "at least the thesis's share of correspondences with each method, at a tenth \
                    of its time",
        reading: read_correspondences,
    },
    ThesisTable {
        number: "4.2",
        title: "Matching while walking forward (80 pairs)",
        experiment: "forward-matching",
        thesis: "59.8 % correspondences; vanishing points concordant with SIFT flow in 73 of 80 \
                 pairs (91.2 %)",
        criterion: "vanishing points within 3° of the true heading at least as often as the \
                    thesis's agreed with SIFT flow",
        reading: read_forward_matching,
    },
    ThesisTable {
        number: "4.3",
        title: "Forward control (FORWARD 1.5 m, 50 runs)",
        experiment: "forward-control",
        thesis: "43 of 50 correct (86.0 %), 5 left deviations, 1 right deviation",
        criterion: "correct = the action completed, walked 1.5 m ± 10 %, final |lateral| < 10 cm \
                    and |heading| < 5° against the start pose's line, no wall contact",
        reading: read_forward_control,
    },
    ThesisTable {
        number: "4.4",
        title: "Matching while turning (125 pairs)",
        experiment: "turn-matching",
        thesis: "85.7 % correspondences over 125 images",
        criterion: "at least the thesis's share of correspondences with the head holding the view",
        reading: read_turn_matching,
    },
    ThesisTable {
        number: "4.5",
        title: "Turn control (±20, ±45, ±90°, 20 runs each)",
        experiment: "turn-control",
        thesis: "correct of 20: −90° 14, −45° 19, −20° 18, +20° 19, +45° 17, +90° 16 (103 of 120, \
                 85.8 %)",
        criterion: "correct = the action completed and the final heading is within ±5° of the \
                    target",
        reading: read_turn_control,
    },
    ThesisTable {
        number: "4.6",
        title: "Image retrieval: successful outputs for different dictionary lengths",
        experiment: "retrieval",
        thesis: "successful first / 2 / 3 / 4 first outputs: 25 words 18 / 14 / 7 / 2; 50 words \
                 23 / 20 / 17 / 8; 100 words 23 / 22 / 17 / 9; 200 words 25 / 23 / 20 / 11",
        criterion: "the experiment's own (its JSON's `criterion`)",
        reading: read_generic,
    },
    ThesisTable {
        number: "4.7",
        title: "Image retrieval with a 200 words' dictionary",
        experiment: "retrieval",
        thesis: "cosine similarities of the first four outputs per query, 0.884 … 0.616 (seven \
                 queries)",
        criterion: "the experiment's own (its JSON's `criterion`)",
        reading: read_generic,
    },
    ThesisTable {
        number: "4.8",
        title: "Image retrieval with a 50 words' dictionary",
        experiment: "retrieval",
        thesis: "\"it is possible to use a state definition of 50 words which retrieves an \
                 acceptable output … similarity distance is more informative using 50 words\" \
                 (§4.9)",
        criterion: "the experiment's own (its JSON's `criterion`)",
        reading: read_generic,
    },
    ThesisTable {
        number: "4.9",
        title: "Robot tracking with the zenith camera",
        experiment: "tracking",
        thesis: "no figures; §4.9: \"About robot tracking, using Region Of interest (ROI) better \
                 results are achieved and with huge time reduction. Algorithm which uses ROI is \
                 faster and more robust than the other one.\"",
        criterion: "the experiment's own (its JSON's `criterion`)",
        reading: read_generic,
    },
    ThesisTable {
        number: "4.10",
        title: "Reinforcement learning in the T-maze",
        experiment: "learning",
        thesis: "no figures; §4.9: \"results obtained from Reinforcement Learning experiment are \
                 not enough to consider solved Goal 6: To achieve Aibo find the exit of a T-maze \
                 in the real world. But it seems that results are sensible to parameters \
                 modification and its behavior changes along the experiment. Therefore, this \
                 result is not enough but is promising\"",
        criterion: "the experiment's own (its JSON's `criterion`)",
        reading: read_generic,
    },
];

/// The tables an experiment answers.
pub fn tables_of(experiment: &str) -> Vec<&'static ThesisTable> {
    THESIS_TABLES
        .iter()
        .filter(|t| t.experiment == experiment)
        .collect()
}

fn f(v: &Value, path: &[&str]) -> Option<f64> {
    path.iter().try_fold(v, |v, k| v.get(*k))?.as_f64()
}

fn ci(v: &Value, path: &[&str]) -> String {
    match path
        .iter()
        .try_fold(v, |v, k| v.get(*k))
        .and_then(Value::as_array)
    {
        Some(a) if a.len() == 2 => format!(
            " [{:.1}, {:.1}]",
            a[0].as_f64().unwrap_or(f64::NAN),
            a[1].as_f64().unwrap_or(f64::NAN)
        ),
        _ => String::new(),
    }
}

fn read_correspondences(v: &Value) -> Option<String> {
    let o = v.get("ours")?;
    let ex = f(o, &["exhaustive", "correspondence_pct"])?;
    let kd = f(o, &["kdtree", "correspondence_pct"])?;
    let nn = f(o, &["kdtree_thesis_budget", "true_nearest_neighbour_pct"]);
    let t = v.get("timing");
    let ms = |k: &str| t.and_then(|t| f(t, &[k])).unwrap_or(f64::NAN);
    Some(format!(
        "Exhaustive {ex:.1} % ({:.2} ms) and KD-tree {kd:.1} % ({:.2} ms) against the thesis's \
         62.1 % and 59.4 %; at the thesis's budget the KD-tree finds {} of the true nearest \
         neighbours.",
        ms("exhaustive_ms_per_pair"),
        ms("kdtree_ms_per_pair"),
        nn.map_or("–".to_string(), |n| format!("{n:.1} %"))
    ))
}

fn read_forward_matching(v: &Value) -> Option<String> {
    let o = v.get("ours")?;
    let estimates = o.get("estimates")?.as_array()?;
    let share = |i: usize| {
        estimates
            .get(i)
            .and_then(|e| e.get("within_3_deg_pct"))
            .and_then(Value::as_f64)
            .unwrap_or(f64::NAN)
    };
    Some(format!(
        "Within 3° of the truth: {:.1} % per pair, {:.1} % averaged over h (what the controller \
         uses), {:.1} % RANSAC, against 91.2 % concordance with SIFT flow; correspondences \
         {:.1} % against 59.8 %.",
        share(0),
        share(1),
        share(2),
        f(o, &["correspondence_pct"])?
    ))
}

fn read_forward_control(v: &Value) -> Option<String> {
    let c = v.get("closed_loop")?;
    let o = v.get("open_loop")?;
    Some(format!(
        "Closed loop {} of {} correct ({:.1} %{}), open loop {} of {} ({:.1} %{}), against the \
         thesis's 86.0 % on the real Aibo.",
        c.get("correct")?,
        c.get("runs")?,
        f(c, &["correct_pct"])?,
        ci(c, &["correct_ci95_pct"]),
        o.get("correct")?,
        o.get("runs")?,
        f(o, &["correct_pct"])?,
        ci(o, &["correct_ci95_pct"]),
    ))
}

fn read_turn_matching(v: &Value) -> Option<String> {
    let o = v.get("ours")?;
    let held = f(o, &["head_holding_the_view", "correspondence_pct"])?;
    let d = |k: &str| f(o, &["diagnostics", k, "correspondence_pct"]);
    let pc = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x:.1} %"));
    Some(format!(
        "{held:.1} % with the head holding the view against the thesis's 85.7 %; diagnostics: \
         standing still {} (identical frames), standing with the head panning {} (image motion \
         without the gait), holding without the ratio test {}.",
        pc(d("standing_still")),
        pc(d("standing_head_panning")),
        pc(d("head_holding_the_view_without_ratio_test"))
    ))
}

fn read_turn_control(v: &Value) -> Option<String> {
    let rows = v.get("rows")?.as_array()?;
    let (mut c, mut o, mut n) = (0u64, 0u64, 0u64);
    for r in rows {
        c += r.get("closed_loop")?.get("correct")?.as_u64()?;
        o += r.get("open_loop")?.get("correct")?.as_u64()?;
        n += r.get("closed_loop")?.get("runs")?.as_u64()?;
    }
    let [lo, hi] = super::stats::wilson(c as usize, n as usize);
    Some(format!(
        "Closed loop {c} of {n} turns correct ({:.1} % [{:.1}, {:.1}]), open loop {o} of {n}, \
         against the thesis's 103 of 120 (85.8 %).",
        100.0 * c as f64 / n.max(1) as f64,
        100.0 * lo,
        100.0 * hi
    ))
}

/// For experiments whose JSON this module does not know: its criterion, if any.
fn read_generic(v: &Value) -> Option<String> {
    v.get("criterion")
        .and_then(Value::as_str)
        .map(|c| format!("Judged by: {c}. Figures in the table above."))
}
