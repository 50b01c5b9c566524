//! `hyperbeam study plot DIR --x KEY [--y KEY] --value COLUMN`: a column of the study's table
//! over one parameter (a line per combination of the others; dots for a sampled study) or two
//! (a heat map of a grid), PNG + SVG through the figures' plot layer.

use super::plan::Manifest;
use super::spec::StudyError;
use super::table::{CaseRow, CaseStatus, METRICS};
use crate::figures::plot::{
    BLUE, GREEN, GREY, ORANGE, PURPLE, VERMILION, max_of, min_of, nice_ticks,
};
use crate::figures::{Cell, ColourScale, Dot, Figure, Line, Panel, Stroke, render};
use anyhow::Result;
use clap::Args;
use std::io::Write;
use std::ops::Range;
use std::path::PathBuf;
use std::process::ExitCode;

/// `hyperbeam study plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The study directory (with study.json and cases.parquet).
    pub dir: PathBuf,
    /// The parameter on the x axis (its key).
    #[arg(long)]
    pub x: String,
    /// A second parameter: a heat map over x and y.
    #[arg(long)]
    pub y: Option<String>,
    /// The column to show (a result such as onset_time_s, or steps, wall_s).
    #[arg(long)]
    pub value: String,
    /// Where the PNG and SVG go (default: the study directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The columns a plot may show.
fn value_columns() -> Vec<&'static str> {
    let mut names: Vec<&str> = METRICS.iter().map(|m| m.name).collect();
    names.extend(["steps", "wall_s"]);
    names
}

fn value_of(row: &CaseRow, column: &str) -> Option<f64> {
    match column {
        "steps" => row.steps.map(|s| s as f64),
        "wall_s" => row.wall_s,
        _ => METRICS
            .iter()
            .position(|m| m.name == column)
            .and_then(|m| row.metrics[m]),
    }
}

/// Draw the plot.
pub fn plot(args: &PlotArgs) -> Result<ExitCode> {
    let dir = &args.dir;
    let manifest_path = dir.join("study.json");
    let fail =
        |message: String| -> anyhow::Error { StudyError::new(&manifest_path, message).into() };
    let text = std::fs::read_to_string(&manifest_path).map_err(|e| {
        fail(format!(
            "cannot read (run or merge the study into {} first): {e}",
            dir.display()
        ))
    })?;
    let manifest: Manifest =
        serde_json::from_str(&text).map_err(|e| fail(format!("not a study manifest: {e}")))?;
    let columns = manifest.columns().map_err(fail)?;
    let keys: Vec<String> = columns.parameters.iter().map(|p| p.key.clone()).collect();
    let axis = |key: &str, option: &str| {
        let j = keys.iter().position(|k| k == key).ok_or_else(|| {
            fail(format!(
                "--{option} {key}: not a parameter of this study (its parameters: {})",
                keys.join(", ")
            ))
        })?;
        if columns.parameters[j].kind == scenario::keys::KeyKind::Text {
            return Err(fail(format!(
                "--{option} {key}: a key given by name ({}), not a number an axis can carry; read the table by it instead",
                columns.parameters[j].choices.join(", ")
            )));
        }
        Ok(j)
    };
    let x = axis(&args.x, "x")?;
    let y = args.y.as_deref().map(|key| axis(key, "y")).transpose()?;
    if y == Some(x) {
        return Err(fail("--y: must differ from --x".into()));
    }
    if !value_columns().contains(&args.value.as_str()) {
        return Err(fail(format!(
            "--value {}: not a result column (one of {})",
            args.value,
            value_columns().join(", ")
        )));
    }
    let rows = columns.read_parquet(&dir.join("cases.parquet"), &manifest.study_sha256)?;
    let sampled = manifest.seed.is_some();
    let figure = match y {
        None => line_figure(&manifest, &keys, &rows, x, &args.value, sampled),
        Some(y) => heat_map(&manifest, &keys, &rows, x, y, &args.value).map_err(fail)?,
    };
    let out = args.out.as_deref().unwrap_or(dir);
    crate::commands::output::ensure_writable_dir(out)?;
    let [png, svg] = render(&figure, out)?;
    let mut stdout = crate::commands::output::stdout();
    writeln!(stdout, "{}\n{}", png.display(), svg.display())?;
    stdout.flush()?;
    Ok(ExitCode::SUCCESS)
}

/// The column's words on two lines (the colour bar is narrow).
fn bar_title(column: &str) -> String {
    let words: Vec<&str> = column.split('_').collect();
    let half = words.len().div_ceil(2);
    format!("{}\n{}", words[..half].join(" "), words[half..].join(" "))
}

/// A file stem from the column and keys.
fn stem(parts: &[&str]) -> String {
    let name: String = parts
        .join("-")
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("study-{name}")
}

fn title(manifest: &Manifest) -> String {
    let description = manifest
        .study
        .get("description")
        .and_then(|d| d.as_str())
        .unwrap_or("");
    if description.is_empty() {
        manifest.study_file.clone()
    } else {
        description.to_string()
    }
}

/// (lo, hi) padded by 5 % (a flat range opened to ±1).
fn range_of(values: impl Iterator<Item = f64> + Clone) -> Range<f64> {
    let (lo, hi) = (min_of(values.clone()), max_of(values));
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1.0) * 0.05
    };
    lo - pad..hi + pad
}

fn line_figure(
    manifest: &Manifest,
    keys: &[String],
    rows: &[CaseRow],
    x: usize,
    value: &str,
    sampled: bool,
) -> Figure {
    let points: Vec<(Vec<f64>, f64, f64)> = rows
        .iter()
        .filter(|r| r.status == CaseStatus::Completed)
        .filter_map(|r| value_of(r, value).map(|v| (r.values.clone(), r.values[x], v)))
        .collect();
    let mut panel = Panel::new(
        &format!("{value} over {}", keys[x]),
        &keys[x],
        value,
        range_of(points.iter().map(|p| p.1)),
        range_of(points.iter().map(|p| p.2)),
    );
    let palette = [BLUE, VERMILION, GREEN, ORANGE, PURPLE, GREY];
    if sampled {
        panel.dots = points
            .iter()
            .map(|p| Dot {
                at: (p.1, p.2),
                label: String::new(),
                color: BLUE,
                offset: (0, 0),
            })
            .collect();
    } else {
        // One line per combination of the other parameters, in the table's order.
        type Group = (Vec<f64>, Vec<(f64, f64)>);
        let mut groups: Vec<Group> = Vec::new();
        for (values, px, pv) in &points {
            let others: Vec<f64> = values
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != x)
                .map(|(_, v)| *v)
                .collect();
            match groups.iter_mut().find(|(o, _)| *o == others) {
                Some((_, line)) => line.push((*px, *pv)),
                None => groups.push((others, vec![(*px, *pv)])),
            }
        }
        let other_keys: Vec<&String> = keys
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != x)
            .map(|(_, k)| k)
            .collect();
        for (k, (others, mut line)) in groups.into_iter().enumerate() {
            line.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = other_keys
                .iter()
                .zip(&others)
                .map(|(key, v)| format!("{key} = {v}"))
                .collect::<Vec<_>>()
                .join(", ");
            panel.lines.push(Line {
                label: if label.is_empty() {
                    value.to_string()
                } else {
                    label
                },
                points: line,
                color: palette[k % palette.len()],
                stroke: if k < palette.len() {
                    Stroke::Solid
                } else {
                    Stroke::Dashed
                },
                width: 3,
            });
        }
    }
    let shown = points.len();
    Figure {
        name: stem(&[value, &keys[x]]),
        title: title(manifest),
        panels: vec![panel],
        notes: vec![format!(
            "{shown} of {} cases shown (completed, with a value: an event that did not happen has none).",
            rows.len()
        )],
        size: (1400, 900),
    }
}

/// The cell edges of sorted distinct values: midpoints between neighbours, the end cells as
/// wide as their neighbours' halves.
fn edges(values: &[f64]) -> Vec<f64> {
    if values.len() == 1 {
        let half = values[0].abs().max(1.0) * 0.05;
        return vec![values[0] - half, values[0] + half];
    }
    let mut e = vec![values[0] - 0.5 * (values[1] - values[0])];
    e.extend(values.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    let n = values.len();
    e.push(values[n - 1] + 0.5 * (values[n - 1] - values[n - 2]));
    e
}

fn distinct(rows: &[CaseRow], j: usize) -> Vec<f64> {
    let mut v: Vec<f64> = rows.iter().map(|r| r.values[j]).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

fn heat_map(
    manifest: &Manifest,
    keys: &[String],
    rows: &[CaseRow],
    x: usize,
    y: usize,
    value: &str,
) -> Result<Figure, String> {
    if manifest.seed.is_some() {
        return Err(
            "a heat map needs a grid study (this one is sampled): plot one parameter".into(),
        );
    }
    let others: Vec<usize> = (0..keys.len()).filter(|j| *j != x && *j != y).collect();
    if let Some(&j) = others.iter().find(|&&j| distinct(rows, j).len() > 1) {
        return Err(format!(
            "{} varies too: a heat map shows two parameters with the others fixed",
            keys[j]
        ));
    }
    if rows.is_empty() {
        return Err("the table has no rows".into());
    }
    let (xs, ys) = (distinct(rows, x), distinct(rows, y));
    let (xe, ye) = (edges(&xs), edges(&ys));
    let index = |values: &[f64], v: f64| values.iter().position(|&u| u == v).unwrap_or(0);
    let cells: Vec<Cell> = rows
        .iter()
        .filter(|r| r.status == CaseStatus::Completed)
        .filter_map(|r| {
            let v = value_of(r, value)?;
            let (i, k) = (index(&xs, r.values[x]), index(&ys, r.values[y]));
            Some(Cell {
                x: xe[i]..xe[i + 1],
                y: ye[k]..ye[k + 1],
                value: v,
            })
        })
        .collect();
    let (lo, hi) = (
        min_of(cells.iter().map(|c| c.value)),
        max_of(cells.iter().map(|c| c.value)),
    );
    let (lo, hi) = if cells.is_empty() {
        (0.0, 1.0)
    } else if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    };
    let mut panel = Panel::new(
        &format!("{value} over {} and {}", keys[x], keys[y]),
        &keys[x],
        &keys[y],
        xe[0]..xe[xe.len() - 1],
        ye[0]..ye[ye.len() - 1],
    );
    panel.coloured = Some((
        Vec::new(),
        ColourScale {
            min: lo,
            max: hi,
            title: bar_title(value),
            ticks: nice_ticks(lo, hi, 5),
            sequential: true,
        },
    ));
    let shown = cells.len();
    panel.cells = cells;
    Ok(Figure {
        name: stem(&[value, &keys[x], &keys[y]]),
        title: title(manifest),
        panels: vec![panel],
        notes: vec![format!(
            "{shown} of {} cases coloured; a blank cell has no value (the event did not happen, or the case failed).",
            rows.len()
        )],
        size: (1400, 900),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ACCEL: &str = "flight.accel_m_s2";
    const BURN: &str = "flight.burn[0].rate_kg_m_s";

    fn manifest(seed: Option<u64>) -> Manifest {
        serde_json::from_value(serde_json::json!({
            "hyperbeam_version": "test",
            "study_file": "grid.study.toml",
            "study": { "description": "a grid" },
            "study_text": "",
            "case_count": 6,
            "seed": seed,
            "shard": null,
            "parameters": [],
            "files": [],
            "study_sha256": "0",
            "cases_in_table": 6,
            "complete": true,
        }))
        .expect("manifest")
    }

    /// A row with `onset_time_s` = `onset` (None: the event did not happen).
    fn row(case: u64, values: [f64; 2], status: CaseStatus, onset: Option<f64>) -> CaseRow {
        let mut metrics = [None; METRICS.len()];
        metrics[1] = onset;
        CaseRow {
            case,
            values: values.to_vec(),
            status,
            error: None,
            metrics,
            steps: Some(10),
            wall_s: Some(0.1),
        }
    }

    /// A 3 × 2 grid, x = 1, 2, 4 and y = 10, 20: one case failed (with a value from before it
    /// failed), one without an onset.
    fn grid() -> Vec<CaseRow> {
        use CaseStatus::{Completed, Failed};
        vec![
            row(0, [1.0, 10.0], Completed, Some(0.5)),
            row(1, [2.0, 10.0], Completed, Some(0.6)),
            row(2, [4.0, 10.0], Failed, Some(0.7)),
            row(3, [1.0, 20.0], Completed, None),
            row(4, [2.0, 20.0], Completed, Some(0.8)),
            row(5, [4.0, 20.0], Completed, Some(0.9)),
        ]
    }

    fn keys() -> Vec<String> {
        vec![ACCEL.to_string(), BURN.to_string()]
    }

    /// Each case's cell spans the midpoints to its neighbours (the end cells as wide as their
    /// inner halves); the failed case and the one without a value are blank; the note counts
    /// them; the file name carries the column and both keys. Guards the axes, the blank cells
    /// and the file names.
    #[test]
    fn a_heat_map_puts_each_case_in_its_cell_and_leaves_the_rest_blank() {
        let figure =
            heat_map(&manifest(None), &keys(), &grid(), 0, 1, "onset_time_s").expect("a grid");
        assert_eq!(
            figure.name,
            "study-onset_time_s-flight_accel_m_s2-flight_burn_0__rate_kg_m_s"
        );
        assert_eq!(figure.title, "a grid");
        let panel = &figure.panels[0];
        assert_eq!((panel.x.start, panel.x.end), (0.5, 5.0));
        assert_eq!((panel.y.start, panel.y.end), (5.0, 25.0));
        assert_eq!(
            (panel.x_desc.as_str(), panel.y_desc.as_str()),
            (ACCEL, BURN)
        );
        let cells: Vec<_> = panel
            .cells
            .iter()
            .map(|c| (c.x.start, c.x.end, c.y.start, c.y.end, c.value))
            .collect();
        assert_eq!(
            cells,
            [
                (0.5, 1.5, 5.0, 15.0, 0.5),
                (1.5, 3.0, 5.0, 15.0, 0.6),
                (1.5, 3.0, 15.0, 25.0, 0.8),
                (3.0, 5.0, 15.0, 25.0, 0.9),
            ]
        );
        let (_, scale) = panel.coloured.as_ref().expect("a colour scale");
        assert_eq!((scale.min, scale.max), (0.5, 0.9));
        assert!(
            figure.notes[0].starts_with("4 of 6 cases coloured"),
            "{:?}",
            figure.notes
        );
    }

    /// A heat map is refused for a sampled study and when a third parameter varies.
    #[test]
    fn a_heat_map_needs_a_grid_over_exactly_its_two_keys() {
        let sampled = heat_map(&manifest(Some(7)), &keys(), &grid(), 0, 1, "onset_time_s");
        assert!(sampled.is_err_and(|e| e.contains("needs a grid study")));
        let mut three = grid();
        for (k, r) in three.iter_mut().enumerate() {
            r.values.push(k as f64);
        }
        let mut keys = keys();
        keys.push("flight.initial_speed_m_s".into());
        let varying = heat_map(&manifest(None), &keys, &three, 0, 1, "onset_time_s");
        assert!(varying.is_err_and(|e| e.contains("flight.initial_speed_m_s varies too")),);
    }

    /// Over one key of a grid: a line per value of the other key, its points sorted by x, the
    /// blank cases left out; a sampled study gets dots. Guards the grouping and the counts.
    #[test]
    fn a_line_plot_draws_a_line_per_value_of_the_other_key() {
        let mut rows = grid();
        rows.swap(0, 1);
        let figure = line_figure(&manifest(None), &keys(), &rows, 0, "onset_time_s", false);
        assert_eq!(figure.name, "study-onset_time_s-flight_accel_m_s2");
        let panel = &figure.panels[0];
        let lines: Vec<_> = panel
            .lines
            .iter()
            .map(|l| (l.label.clone(), l.points.clone()))
            .collect();
        assert_eq!(
            lines,
            [
                (format!("{BURN} = 10"), vec![(1.0, 0.5), (2.0, 0.6)]),
                (format!("{BURN} = 20"), vec![(2.0, 0.8), (4.0, 0.9)]),
            ]
        );
        assert!(panel.dots.is_empty());
        assert!(
            figure.notes[0].starts_with("4 of 6 cases shown"),
            "{:?}",
            figure.notes
        );
        let dots = line_figure(&manifest(Some(1)), &keys(), &rows, 1, "onset_time_s", true);
        let panel = &dots.panels[0];
        assert!(panel.lines.is_empty());
        let mut at: Vec<_> = panel.dots.iter().map(|d| d.at).collect();
        at.sort_by(|a, b| a.1.total_cmp(&b.1));
        assert_eq!(at, [(10.0, 0.5), (10.0, 0.6), (20.0, 0.8), (20.0, 0.9)]);
    }
}
