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
        criterion: "an output is successful when ground truth puts its view near the query's \
                    pose (the thesis judged by eye)",
        reading: read_retrieval_counts,
    },
    ThesisTable {
        number: "4.7",
        title: "Image retrieval with a 200 words' dictionary",
        experiment: "retrieval",
        thesis: "cosine similarities of the first four outputs per query, 0.884 … 0.616 (seven \
                 queries)",
        criterion: "an output is successful when ground truth puts its view near the query's \
                    pose (the thesis judged by eye)",
        reading: read_retrieval_200,
    },
    ThesisTable {
        number: "4.8",
        title: "Image retrieval with a 50 words' dictionary",
        experiment: "retrieval",
        thesis: "\"it is possible to use a state definition of 50 words which retrieves an \
                 acceptable output … similarity distance is more informative using 50 words\" \
                 (§4.9)",
        criterion: "an output is successful when ground truth puts its view near the query's \
                    pose (the thesis judged by eye)",
        reading: read_retrieval_50,
    },
    ThesisTable {
        number: "4.9",
        title: "Robot tracking with the zenith camera",
        experiment: "tracking",
        thesis: "no figures; §4.9: \"About robot tracking, using Region Of interest (ROI) better \
                 results are achieved and with huge time reduction. Algorithm which uses ROI is \
                 faster and more robust than the other one.\"",
        criterion: "the experiment's own (its JSON's `criterion`)",
        reading: read_tracking,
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
        criterion: "learned = the goal in three consecutive experiments; a fresh episode is \
                    successful when ground truth puts the robot at the goal",
        reading: read_learning,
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

/// The thesis's Table 4.6: successful first 1 / 2 / 3 / 4 outputs of 25 queries, per
/// dictionary length.
const THESIS_RETRIEVAL: [(u64, [u64; 4]); 4] = [
    (25, [18, 14, 7, 2]),
    (50, [23, 20, 17, 8]),
    (100, [23, 22, 17, 9]),
    (200, [25, 23, 20, 11]),
];

/// The retrieval JSON's entry for a dictionary of `words` words.
fn dictionary_entry(v: &Value, words: u64) -> Option<&Value> {
    v.get("dictionaries")?
        .as_array()?
        .iter()
        .find(|d| d.get("words").and_then(Value::as_u64) == Some(words))
}

/// "a/b" for the k-th (0-based) of an entry's `first_k_success` over its `answerable`.
fn first_k(d: &Value, k: usize) -> Option<String> {
    let n = d.get("first_k_success")?.as_array()?.get(k)?.as_u64()?;
    let of = d.get("answerable")?.as_array()?.get(k)?.as_u64()?;
    Some(format!("{n}/{of}"))
}

fn read_retrieval_counts(v: &Value) -> Option<String> {
    let mut parts = Vec::new();
    for d in v.get("dictionaries")?.as_array()? {
        let w = d.get("words")?.as_u64()?;
        let thesis = THESIS_RETRIEVAL
            .iter()
            .find(|t| t.0 == w)
            .map_or("–".to_string(), |t| {
                format!("{} and {} of 25", t.1[0], t.1[3])
            });
        parts.push(format!(
            "{w} words: first output {}, all first four {} (thesis {thesis})",
            first_k(d, 0)?,
            first_k(d, 3)?
        ));
    }
    if parts.is_empty() {
        return None;
    }
    Some(format!(
        "Successful outputs of the answerable queries (success judged by ground truth: the view \
         within the JSON's `criterion` of the query's pose; the thesis judged by eye): {}.",
        parts.join("; ")
    ))
}

/// Same-place against different-place similarity at one dictionary length.
fn read_similarity(v: &Value, words: u64, thesis: &str) -> Option<String> {
    let Some(d) = dictionary_entry(v, words) else {
        let built: Vec<String> = v
            .get("dictionaries")?
            .as_array()?
            .iter()
            .filter_map(|d| d.get("words")?.as_u64().map(|w| w.to_string()))
            .collect();
        return Some(format!(
            "Not measured at this size: no {words}-word dictionary was built (built: {} words; \
             `--full` builds 25, 50, 100 and 200).",
            built.join(", ")
        ));
    };
    let same = f(d, &["same_place_similarity"])?;
    let diff = f(d, &["different_place_similarity"])?;
    Some(format!(
        "At {words} words a view of the same place scores {same:.3} on average and any other \
         view {diff:.3} (a margin of {:.3}); first output right for {} answerable queries, all \
         first four for {}; the thesis: {thesis}.",
        same - diff,
        first_k(d, 0)?,
        first_k(d, 3)?
    ))
}

fn read_retrieval_200(v: &Value) -> Option<String> {
    read_similarity(
        v,
        200,
        "cosine similarities 0.884 … 0.616 of its first four outputs, 25 of 25 first outputs \
         right",
    )
}

fn read_retrieval_50(v: &Value) -> Option<String> {
    read_similarity(
        v,
        50,
        "23 of 25 first outputs right, \"acceptable\" and \"more informative\" than 200 words",
    )
}

fn read_tracking(v: &Value) -> Option<String> {
    let mode = |m: &str, k: &str, kind: &str| f(v, &[m, k, kind]);
    let (roi, full) = ("roi", "full");
    let rate = |m: &str, kind: &str| mode(m, "detection_rate", kind).map(|r| 100.0 * r);
    let speedup = f(v, &["timing", "roi_speedup", "clear"]);
    Some(format!(
        "ROI: {:.1} % of clear frames detected ({:.1} % with occluders), {:.2} ms a frame, \
         median error {:.1} cm, {} false detections; whole frame: {:.1} % ({:.1} %), {:.2} ms, \
         {} false detections; the ROI is {} faster — the thesis's claim (faster and more \
         robust with the ROI) {}.",
        rate(roi, "clear")?,
        rate(roi, "occluded").unwrap_or(f64::NAN),
        mode(roi, "ms_per_frame", "clear")?,
        mode(roi, "position_error_cm_median", "clear").unwrap_or(f64::NAN),
        v.get(roi)?.get("false_detections")?.get("clear")?,
        rate(full, "clear")?,
        rate(full, "occluded").unwrap_or(f64::NAN),
        mode(full, "ms_per_frame", "clear")?,
        v.get(full)?.get("false_detections")?.get("clear")?,
        speedup.map_or("–".to_string(), |s| format!("{s:.1}×")),
        if speedup.is_some_and(|s| s > 1.0) && rate(roi, "clear")? >= rate(full, "clear")? {
            "holds here"
        } else {
            "does not hold here"
        }
    ))
}

fn read_learning(v: &Value) -> Option<String> {
    let mut parts = Vec::new();
    for group in ["configs", "baselines"] {
        for r in v.get(group)?.as_array()? {
            let pct = |k: &str| f(r, &[k]).map(|x| 100.0 * x);
            let interval = |k: &str| {
                r.get(k)
                    .and_then(Value::as_array)
                    .filter(|a| a.len() == 2)
                    .map_or(String::new(), |a| {
                        format!(
                            " [{:.0}, {:.0}]",
                            100.0 * a[0].as_f64().unwrap_or(f64::NAN),
                            100.0 * a[1].as_f64().unwrap_or(f64::NAN)
                        )
                    })
            };
            parts.push(format!(
                "{} in {}: learned in {} of {} runs ({:.0} %{}), fresh greedy success {:.0} %{}",
                r.get("name")?.as_str()?,
                r.get("world")?.as_str()?,
                r.get("learned")?,
                r.get("runs")?,
                pct("learned_rate")?,
                interval("learned_rate_ci95"),
                pct("fresh_success_rate")?,
                interval("fresh_success_rate_ci95"),
            ));
        }
    }
    let open = v.get("actions").and_then(Value::as_str) == Some("open");
    // The research goal (issue 12): `robust` learns in ≥ 90 % of its runs and its greedy
    // policies reach the goal in ≥ 90 % of fresh episodes, in every world.
    let robust: Vec<&Value> = v
        .get("configs")?
        .as_array()?
        .iter()
        .filter(|r| r.get("name").and_then(Value::as_str) == Some("robust"))
        .collect();
    let goal = if robust.is_empty() {
        "`robust` was not run, so the goal (`robust` learning in at least 9 of 10 runs, its \
         greedy policies reaching the goal in at least 90 % of fresh episodes) is not judged"
            .to_string()
    } else {
        let met = robust.iter().all(|r| {
            f(r, &["learned_rate"]).is_some_and(|x| x >= 0.9)
                && f(r, &["fresh_success_rate"]).is_some_and(|x| x >= 0.9)
        });
        format!(
            "the goal (`robust` learning in at least 9 of 10 runs, its greedy policies reaching \
             the goal in at least 90 % of fresh episodes) is {}",
            if met { "met" } else { "not met" }
        )
    };
    Some(format!(
        "{}{}. The thesis's robot did not learn the maze (its verdict above); here {goal}.",
        if open {
            "OPEN-LOOP actions (a test/smoke mode, not the learning experiment): "
        } else {
            "Closed-loop actions: "
        },
        parts.join("; ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn table(number: &str) -> &'static ThesisTable {
        THESIS_TABLES.iter().find(|t| t.number == number).unwrap()
    }

    fn retrieval() -> Value {
        json!({"dictionaries": [
            {"words": 25, "answerable": [24, 24, 23, 20], "first_k_success": [17, 12, 6, 1],
             "same_place_similarity": 0.81, "different_place_similarity": 0.52},
            {"words": 50, "answerable": [24, 24, 23, 20], "first_k_success": [21, 15, 9, 3],
             "same_place_similarity": 0.74, "different_place_similarity": 0.41},
        ]})
    }

    #[test]
    fn the_retrieval_readings_name_our_counts_beside_the_thesis() {
        let r = (table("4.6").reading)(&retrieval()).unwrap();
        assert!(
            r.contains("25 words: first output 17/24, all first four 1/20 (thesis 18 and 2 of 25)"),
            "{r}"
        );
        assert!(
            r.contains("50 words: first output 21/24, all first four 3/20 (thesis 23 and 8 of 25)"),
            "{r}"
        );
        let r = (table("4.8").reading)(&retrieval()).unwrap();
        assert!(
            r.contains("0.740") && r.contains("0.410") && r.contains("margin of 0.330"),
            "{r}"
        );
        // --quick builds no 200-word dictionary: said, not made up.
        let r = (table("4.7").reading)(&retrieval()).unwrap();
        assert!(
            r.starts_with("Not measured at this size") && r.contains("25, 50"),
            "{r}"
        );
    }

    #[test]
    fn the_tracking_reading_judges_the_thesis_claim() {
        let mode = |rate: f64, ms: f64| {
            json!({"detection_rate": {"clear": rate, "occluded": rate - 0.1},
                   "ms_per_frame": {"clear": ms, "occluded": ms},
                   "position_error_cm_median": {"clear": 0.8, "occluded": 1.0},
                   "false_detections": {"clear": 0, "occluded": 1}})
        };
        let v = json!({"roi": mode(1.0, 0.2), "full": mode(0.99, 2.0),
                       "timing": {"roi_speedup": {"clear": 10.0}}});
        let r = (table("4.9").reading)(&v).unwrap();
        assert!(
            r.contains("100.0 % of clear frames") && r.contains("10.0× faster"),
            "{r}"
        );
        assert!(r.contains("holds here"), "{r}");
        let v = json!({"roi": mode(0.9, 0.2), "full": mode(0.99, 2.0),
                       "timing": {"roi_speedup": {"clear": 10.0}}});
        let r = (table("4.9").reading)(&v).unwrap();
        assert!(r.contains("does not hold here"), "{r}");
    }

    #[test]
    fn the_learning_reading_gives_each_learner_its_rates_and_the_mode() {
        let row = |name: &str, learned: u64| {
            json!({"name": name, "world": "tmaze", "runs": 4, "learned": learned,
                   "learned_rate": learned as f64 / 4.0, "learned_rate_ci95": [0.1, 0.9],
                   "fresh_success_rate": 0.25, "fresh_success_rate_ci95": [0.1, 0.5]})
        };
        let v = json!({"configs": [row("robust", 3)], "baselines": [row("random", 0)],
                       "actions": "closed"});
        let r = (table("4.10").reading)(&v).unwrap();
        assert!(r.starts_with("Closed-loop actions"), "{r}");
        assert!(r.contains("robust in tmaze: learned in 3 of 4 runs (75 % [10, 90]), fresh greedy success 25 % [10, 50]"), "{r}");
        assert!(r.contains("random in tmaze: learned in 0 of 4"), "{r}");
        assert!(r.contains("is not met"), "{r}");
        let good = json!({"configs": [{"name": "robust", "world": "tmaze", "runs": 10,
                   "learned": 9, "learned_rate": 0.9, "fresh_success_rate": 0.95}],
                   "baselines": [], "actions": "closed"});
        let r = (table("4.10").reading)(&good).unwrap();
        assert!(r.contains("is met"), "{r}");
        let mut open = v.clone();
        open["actions"] = json!("open");
        assert!(
            (table("4.10").reading)(&open)
                .unwrap()
                .starts_with("OPEN-LOOP")
        );
        // Keys missing: no reading rather than a wrong one.
        assert!((table("4.10").reading)(&json!({})).is_none());
    }
}
