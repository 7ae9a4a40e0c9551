//! Ranking arithmetic (`docs/method.md#ranking`), checked against hand computations.
#![allow(clippy::unwrap_used)]

use pgsel_core::grasp::ranking::{dominates, rank_costs};
use pgsel_core::grasp::{Costs, Objective, PerObjective, Weights};

/// Costs in output order.
fn c(a: [f64; 4]) -> Option<Costs> {
    Some(Costs::from_array(a))
}

const ONES: Weights = Weights {
    collision: 1.0,
    torque: 1.0,
    safety: 1.0,
    manipulability: 1.0,
};

#[test]
fn zscores_sum_to_zero_and_score_is_weighted_sum() {
    let costs = vec![
        c([1.0, 10.0, 3.0, 0.5]),
        None,
        c([2.0, 30.0, 1.0, 0.7]),
        c([6.0, 20.0, 2.0, 0.9]),
    ];
    let w = Weights::from_array([1.0, 2.0, 0.5, 3.0]);
    let r = rank_costs(&costs, &w);
    // Collision: μ = 3, σ = sqrt((4 + 1 + 9)/3).
    let s = (14.0f64 / 3.0).sqrt();
    assert!((r.zscores[0].unwrap().collision - (-2.0 / s)).abs() < 1e-15);
    for i in Objective::ALL {
        let sum: f64 = [0, 2, 3].iter().map(|&g| r.zscores[g].unwrap()[i]).sum();
        assert!(sum.abs() < 1e-12, "objective {i}: {sum}");
    }
    for g in [0, 2, 3] {
        let z = r.zscores[g].unwrap();
        let sc: f64 = Objective::ALL.iter().map(|&i| w[i] * z[i]).sum();
        assert!((r.scores[g].unwrap() - sc).abs() < 1e-15);
    }
    assert_eq!(r.zscores[1], None);
    assert_eq!(r.scores[1], None);
    assert_eq!(r.ranks[1], None);
    assert!(!r.pareto[1]);
    // Ranks are ordinal by score.
    let mut by: Vec<usize> = vec![0, 2, 3];
    by.sort_by(|&a, &b| r.scores[a].unwrap().total_cmp(&r.scores[b].unwrap()));
    for (k, g) in by.iter().enumerate() {
        assert_eq!(r.ranks[*g], Some(k + 1));
    }
    assert_eq!(r.best, Some(by[0]));
    assert_eq!(r.order, by);
    // Winners: the smallest raw cost of each objective.
    assert_eq!(
        r.winners,
        PerObjective::from_array([Some(0), Some(0), Some(2), Some(0)])
    );
    // 0 dominates nothing entirely (2 has a lower safety); 3 is dominated by nobody?
    // 3 = (6, 20, 2, 0.9) vs 0 = (1, 10, 3, 0.5): 0 is worse in safety, so no.
    assert_eq!(r.pareto, vec![true, false, true, true]);
}

#[test]
fn zero_spread_gives_zero_and_ties_go_to_the_lower_index() {
    let costs = vec![c([5.0, 1.0, 1.0, 1.0]); 3];
    let r = rank_costs(&costs, &ONES);
    for g in 0..3 {
        assert_eq!(r.zscores[g].unwrap(), PerObjective::splat(0.0));
        assert_eq!(r.scores[g].unwrap(), 0.0);
    }
    assert_eq!(r.best, Some(0));
    assert_eq!(r.ranks, vec![Some(1), Some(2), Some(3)]);
    assert_eq!(r.winners, PerObjective::splat(Some(0)));
    assert_eq!(r.pareto, vec![true; 3]);
    // A spread below 1e-12 · |μ| counts as zero.
    let big = 1e6;
    let costs = vec![
        c([big, 0.0, 0.0, 0.0]),
        c([big * (1.0 + 1e-16), 0.0, 0.0, 0.0]),
    ];
    let r = rank_costs(&costs, &ONES);
    assert_eq!(r.zscores[1].unwrap().collision, 0.0);
    // Two grasps with mirrored z-scores tie: the lower index wins.
    let costs = vec![c([1.0, 2.0, 0.0, 0.0]), c([2.0, 1.0, 0.0, 0.0])];
    let r = rank_costs(&costs, &ONES);
    assert_eq!(r.scores[0], r.scores[1]);
    assert_eq!(r.best, Some(0));
}

#[test]
fn no_feasible_grasp_means_no_best() {
    let r = rank_costs(&[None, None], &ONES);
    assert_eq!(r.best, None);
    assert_eq!(r.winners, PerObjective::splat(None));
    assert_eq!(r.pareto, vec![false, false]);
}

#[test]
fn dominance_needs_one_strict() {
    let d = |a, b| dominates(&Costs::from_array(a), &Costs::from_array(b));
    assert!(d([1.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0, 2.0]));
    assert!(!d([1.0; 4], [1.0; 4]));
    assert!(!d([0.0, 2.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0]));
}

/// Hostile ids (issue 15): a 65,536-character id and one holding a newline and a terminal
/// escape sequence. The table never panics, shows control characters escaped and long ids
/// shortened; the CSV quotes such fields and keeps them whole.
#[test]
fn hostile_ids_in_table_and_csv() {
    use pgsel_core::grasp::output::{to_csv, to_table, TABLE_ID_CHARS};
    use pgsel_core::prelude::{load_scene, rank, RankOptions};
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/scenes/cylinder_pick_place.yaml");
    let mut r = rank(&load_scene(&path).unwrap(), &RankOptions::default()).unwrap();
    let long = format!("{}end", "x".repeat(65_533));
    let evil = "a\nb\u{1b}[31mred,\"q\"".to_string();
    r.grasps[0].id = long.clone();
    r.grasps[1].id = evil.clone();
    let table = to_table(&r);
    assert!(
        !table.contains('\u{1b}'),
        "a raw escape character in the table"
    );
    assert!(table.contains("a\\nb\\u{1b}[31mred"), "{table}");
    let shown = format!("…{}end", "x".repeat(TABLE_ID_CHARS - 4));
    assert!(table.contains(&shown), "the long id is not shortened");
    assert!(table.lines().all(|l| l.chars().count() < 400));
    let csv = to_csv(&r);
    assert!(csv.contains(&format!(",{long},")));
    assert!(
        csv.contains("\"a\nb\u{1b}[31mred,\"\"q\"\"\""),
        "the CSV field is not quoted"
    );
    // RFC 4180 round trip: a quoted field may span lines.
    let rows = csv_rows(&csv);
    assert_eq!(rows.len(), r.grasps.len() + 1);
    assert_eq!(rows[2][1], evil);
    assert_eq!(rows[1][1], long);
}

/// A minimal RFC 4180 reader, for the test above.
fn csv_rows(s: &str) -> Vec<Vec<String>> {
    let (mut rows, mut row, mut field) = (Vec::new(), Vec::new(), String::new());
    let mut chars = s.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') => quoted = true,
            (false, ',') => row.push(std::mem::take(&mut field)),
            (false, '\n') => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            (false, c) => field.push(c),
        }
    }
    rows
}
