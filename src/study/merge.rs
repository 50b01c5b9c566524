//! `hyperbeam study merge DIR`: the shards of one study (`shard-K-of-N.json` and `.parquet`,
//! K = 0…N−1) joined into `cases.parquet`, `cases.csv` and `study.json`, after checking that
//! they are one study (the same hash) and hold every case exactly once.

use super::plan::{Manifest, Shard};
use super::runner::Layout;
use super::runner::write_table;
use super::spec::StudyError;
use super::table::CaseStatus;
use anyhow::Result;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

/// Merge the shards in `dir`.
pub fn merge(dir: &Path) -> Result<ExitCode> {
    let fail = |message: String| -> anyhow::Error { StudyError::new(dir, message).into() };
    let mut manifests: BTreeMap<u64, (Manifest, Shard)> = BTreeMap::new();
    let entries = std::fs::read_dir(dir)
        .map_err(|e| fail(format!("cannot list the study directory: {e}")))?;
    for entry in entries.flatten() {
        let path = entry.path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        if !(name.starts_with("shard-") && name.ends_with(".json")) {
            continue;
        }
        let text = std::fs::read_to_string(&path)
            .map_err(|e| fail(format!("{name}: cannot read: {e}")))?;
        let manifest: Manifest = serde_json::from_str(&text)
            .map_err(|e| fail(format!("{name}: not a shard manifest: {e}")))?;
        let shard = manifest
            .shard
            .ok_or_else(|| fail(format!("{name}: not a shard's manifest (no shard)")))?;
        if let Some((first, first_shard)) = manifests.values().next() {
            if first.study_sha256 != manifest.study_sha256 {
                return Err(fail(format!(
                    "{name} is of another study (hash {}) than the other shards ({})",
                    manifest.study_sha256, first.study_sha256
                )));
            }
            if first_shard.count != shard.count {
                return Err(fail(format!(
                    "{name} is shard {}/{}, the others are of {} shards",
                    shard.index, shard.count, first_shard.count
                )));
            }
        }
        manifests.insert(shard.index, (manifest, shard));
    }
    let Some((first, shard)) = manifests.values().next().cloned() else {
        return Err(fail(
            "no shard-K-of-N.json here: run the shards with --out pointing at this directory first"
                .into(),
        ));
    };
    let missing: Vec<u64> = (0..shard.count)
        .filter(|k| !manifests.contains_key(k))
        .collect();
    if !missing.is_empty() {
        return Err(fail(format!(
            "shards {missing:?} of {} have no manifest (not run yet?)",
            shard.count
        )));
    }
    let columns = first.columns().map_err(fail)?;
    // Each shard's table on its own: of its slice, in order, nothing interrupted, complete;
    // then the slices (disjoint) hold every case exactly once, checked before anything is
    // written.
    let mut tables = Vec::new();
    for (manifest, shard) in manifests.values() {
        let tag = shard.tag();
        if !manifest.complete {
            return Err(fail(format!(
                "{tag} is not complete ({} rows in its table): run it again with --resume",
                manifest
                    .cases_in_table
                    .map_or("no".into(), |n| n.to_string())
            )));
        }
        let table = dir.join(format!("{tag}.parquet"));
        let mut expected = shard.cases(first.case_count);
        for row in columns.reader(&table, &first.study_sha256)? {
            let row = row?;
            if row.status == CaseStatus::Interrupted {
                return Err(fail(format!(
                    "case {} in {tag} was interrupted: run the shard again with --resume",
                    row.case
                )));
            }
            match expected.next() {
                Some(case) if case == row.case => {}
                Some(case) => {
                    return Err(fail(format!(
                        "{tag}.parquet holds case {} where case {case} should be",
                        row.case
                    )));
                }
                None => {
                    return Err(fail(format!(
                        "{tag}.parquet holds case {} beyond its slice",
                        row.case
                    )));
                }
            }
        }
        if let Some(case) = expected.next() {
            return Err(fail(format!(
                "{tag}.parquet lacks case {case} (and maybe more)"
            )));
        }
        tables.push(table);
    }
    let layout = Layout::whole(dir);
    let runs = tables
        .iter()
        .map(|t| columns.reader(t, &first.study_sha256))
        .collect::<Result<Vec<_>>>()?;
    let mut whole = first.clone();
    whole.shard = None;
    let outcome = write_table(&layout, &columns, runs, &whole, first.case_count)?;
    let rows = outcome.rows;
    let mut stdout = crate::commands::output::stdout();
    writeln!(
        stdout,
        "{}: {} cases from {} shards; table {}",
        dir.display(),
        rows,
        shard.count,
        layout.table().display()
    )?;
    stdout.flush()?;
    Ok(ExitCode::SUCCESS)
}
